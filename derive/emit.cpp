#include "emit.hpp"

#include "factor_plan.hpp"
#include "newton_euler.hpp"
#include "progress.hpp"

#include <kainjow/mustache.hpp>

#include <algorithm>
#include <sys/stat.h>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <unistd.h>

namespace ttgen {

const char* const kGeneratorVersion = "ttgen 0.1.0";

namespace {

using mustache = kainjow::mustache::mustache;
using data = kainjow::mustache::data;

// The strings with `separator` between them.
std::string join(const std::vector<std::string>& items, const std::string& separator) {
  std::string text;
  for (const auto& item : items) text += (text.empty() ? "" : separator) + item;
  return text;
}

// Shortest decimal that round-trips the double.
std::string number(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, r.ptr);
  return s;
}

// How the target language spells what the printed programs need.
struct Syntax {
  bool c = false;
  std::string prefix;  // C: the functions' and enumerators' prefix (the generated name)
  std::string real() const { return c ? "ttgen_real" : "T"; }
  std::string constant(double v) const { return c ? "(ttgen_real)" + number(v) : "T(" + number(v) + ")"; }
  std::string parameter(const std::string& name) const { return (c ? "p->" : "p.") + name; }
  std::string call(const std::string& f, const std::string& arg) const {
    return (c ? "TTGEN_" + upper(f) : "std::" + f) + "(" + arg + ")";
  }
  std::string coordinate(const std::string& name) const { return (c ? prefix + "_k_" : "k_") + name; }
  // A local array of the lanes' data, aligned as the lanes' structs (the templates say why).
  std::string lanes_array(const std::string& declarator) const {
    return c ? real() + " " + declarator + " TTGEN_LANES_ALIGNED;" : "alignas(64) " + real() + " " + declarator + ";";
  }
  static std::string upper(std::string s) {
    for (char& ch : s) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    return s;
  }
};

// Prints a Program's nodes as C++ (or C) expressions over T. Temporaries print as their names;
// single-use nodes are inlined.
class CppPrinter {
 public:
  CppPrinter(const Program& p, bool runtime, const std::set<std::string>& params, const Syntax& syntax)
      : p_(p), runtime_(runtime), params_(params), syntax_(syntax) {}

  bool runtime() const { return runtime_; }
  std::string name(int node) const { return "t" + std::to_string(temp_index_.at(node)); }
  void declare(int node) { temp_index_[node] = static_cast<int>(temp_index_.size()); }
  bool declared(int node) const { return temp_index_.count(node) > 0; }

  std::string expr(int node, bool top = true) const {
    if (!top && declared(node)) return name(node);
    const ProgramNode& n = p_.nodes()[node];
    switch (n.op) {
      case ProgramNode::Op::Const: return syntax_.constant(n.value);
      case ProgramNode::Op::Input: return (runtime_ && params_.count(n.name)) ? syntax_.parameter(n.name) : n.name;
      case ProgramNode::Op::Add: {
        std::string s;
        for (size_t i = 0; i < n.args.size(); ++i) {
          const bool negative = n.signs[i] < 0;
          std::string text = term(n.args[i]);
          const bool inner_sum = !declared(n.args[i]) && p_.nodes()[n.args[i]].op == ProgramNode::Op::Add;
          if (negative && inner_sum) text = "(" + text + ")";
          if (i == 0) s += negative ? "-" + text : text;
          else s += (negative ? " - " : " + ") + text;
        }
        return s;
      }
      case ProgramNode::Op::Mul: return product(n);
      case ProgramNode::Op::Pow: {
        std::string base = factor(n.args[0]), s = base;
        for (int k = 1; k < std::abs(n.exponent); ++k) s += "*" + base;
        return n.exponent < 0 ? syntax_.constant(1) + "/(" + s + ")" : s;
      }
      case ProgramNode::Op::Abs: return syntax_.call(syntax_.c ? "fabs" : "abs", expr(n.args[0], false));
    }
    return "";
  }

  // An output's value: the node times the output's sign.
  std::string output(const ProgramOutput& o) const {
    const std::string text = expr(o.node, false);
    const bool sum = p_.nodes()[o.node].op == ProgramNode::Op::Add && !declared(o.node);
    return o.sign > 0 ? text : (sum ? "-(" + text + ")" : "-" + text);
  }

 private:
  // An operand of a product: parenthesized if it is a sum or a reciprocal.
  std::string factor(int node) const {
    if (declared(node)) return name(node);
    const ProgramNode& n = p_.nodes()[node];
    const std::string s = expr(node, false);
    const bool needs = n.op == ProgramNode::Op::Add || (n.op == ProgramNode::Op::Pow && n.exponent < 0);
    return needs ? "(" + s + ")" : s;
  }
  std::string product(const ProgramNode& n) const {
    std::string s;
    if (n.value != 1.0) s = syntax_.constant(n.value);
    for (int a : n.args) s += (s.empty() ? "" : "*") + factor(a);
    return s;
  }
  // A term of a sum (its sign is the sum's).
  std::string term(int node) const { return declared(node) ? name(node) : expr(node, false); }

  const Program& p_;
  bool runtime_;
  const std::set<std::string>& params_;
  Syntax syntax_;
  std::map<int, int> temp_index_;
};

// The start of a function body: the speeds of the coordinates the program uses, the sin and cos of
// its angles (all of them from one sin_cos call over an array, which the compiler vectorizes),
// then its shared temporaries.
struct FunctionBody {
  data locals{data::type::list}, angles{data::type::list}, temporaries{data::type::list};
  std::string angle_values;  // the initializer of the angles array: "{q[k_psi], q[k_theta]}"
  int angle_count = 0;
  int temps = 0, trig = 0;
  void set_on(data& fn) const {
    fn.set("locals", locals);
    fn.set("has_angles", angle_count > 0);
    fn.set("angle_count", std::to_string(angle_count));
    fn.set("angle_values", angle_values);
    fn.set("angles", angles);
    fn.set("temporaries", temporaries);
  }
};

// A call of an outlined subtree's helper (newton_euler.hpp) inside a function, once for all its
// lanes: lane k's inputs are outputs of the function's program (indices `inputs[k]`), its outputs
// are inputs of it (the symbols `outputs`). The temporaries that read no call's output come before
// the calls.
struct CallSite {
  std::string function;                  // the helper as called
  std::string lanes_type;                // the struct of its lanes' inputs and outputs
  std::string variable;                  // the function's local one
  std::vector<std::vector<int>> inputs;  // per lane: the program's output indices of the values passed
  std::vector<std::string> outputs;      // every lane's outputs, as main reads them
};

FunctionBody program_body(const Program& program, CppPrinter& printer, const Model& model, const Syntax& syntax,
                          const std::vector<CallSite>& calls = {}) {
  FunctionBody b;
  const std::vector<std::string> used = program.inputs();
  const std::set<std::string> used_set(used.begin(), used.end());
  for (const Coordinate& c : model.coordinates) {
    const std::string idx = syntax.coordinate(c.name);
    const auto local = [&](const std::string& name, const std::string& value) {
      if (!used_set.count(name)) return;
      data l;
      l.set("name", name);
      l.set("value", value);
      b.locals.push_back(l);
    };
    local(c.q.get_name(), "q[" + idx + "]");
    local(c.qd.get_name(), "qd[" + idx + "]");
    local(c.qdd.get_name(), "qdd[" + idx + "]");
    const bool sin_used = used_set.count(c.s.get_name()), cos_used = used_set.count(c.c.get_name());
    b.trig += sin_used + cos_used;
    if (sin_used || cos_used) {
      data a;
      a.set("index", std::to_string(b.angle_count++));
      a.set("sin", sin_used);
      a.set("cos", cos_used);
      a.set("s", c.s.get_name());
      a.set("c", c.c.get_name());
      b.angles.push_back(a);
      b.angle_values += (b.angle_values.empty() ? "" : ", ") + std::string("q[") + idx + "]";
    }
  }
  b.angle_values = "{" + b.angle_values + "}";
  // Which nodes read a call's output, directly or through their operands (nodes are in
  // topological order).
  std::set<std::string> call_outputs;
  for (const CallSite& call : calls) call_outputs.insert(call.outputs.begin(), call.outputs.end());
  const auto& nodes = program.nodes();
  std::vector<bool> after_calls(nodes.size(), false);
  for (size_t k = 0; k < nodes.size(); ++k) {
    after_calls[k] = nodes[k].op == ProgramNode::Op::Input && call_outputs.count(nodes[k].name);
    for (int a : nodes[k].args) after_calls[k] = after_calls[k] || after_calls[a];
  }
  const auto temporaries = [&](bool after) {
    for (size_t node = 0; node < nodes.size(); ++node) {
      if (!program.is_temporary(static_cast<int>(node)) || after_calls[node] != after) continue;
      data t;
      const std::string text = printer.expr(static_cast<int>(node));
      printer.declare(static_cast<int>(node));
      t.set("name", printer.name(static_cast<int>(node)));
      t.set("expr", text);
      b.temporaries.push_back(t);
      ++b.temps;
    }
  };
  temporaries(false);
  std::map<int, const ProgramOutput*> output_at;
  for (const ProgramOutput& o : program.outputs()) output_at[o.index] = &o;
  const auto raw = [&](const std::string& line) {
    data t;
    t.set("raw", line);
    b.temporaries.push_back(t);
  };
  for (const CallSite& call : calls) {  // the lanes' inputs, one line per input, then the call
    raw(call.lanes_type + " " + call.variable + ";");
    for (size_t i = 0; i < call.inputs[0].size(); ++i) {
      std::string line;
      for (size_t lane = 0; lane < call.inputs.size(); ++lane) {
        const auto it = output_at.find(call.inputs[lane][i]);
        line += (lane ? " " : "") + call.variable + ".in[" + std::to_string(i) + "][" + std::to_string(lane) +
                "] = " + (it == output_at.end() ? syntax.constant(0) : printer.output(*it->second)) + ";";
      }
      raw(line);
    }
    raw(call.function + "(" + (printer.runtime() ? "p, " : "") + "&" + call.variable + ");");
  }
  temporaries(true);
  return b;
}

// A function's stores of its program's outputs into out[0..size-1]: each output, its mirror right
// after it for a symmetric output (the value is still in a register), then, with `zeros`, the
// structural zeros, one store each (a loop zeroing the whole array first was slower: about 10 % of
// the 18-DOF exact dynamics, measured). A helper stores none: its callers read its structural
// zeros as 0 (name_call_outputs), never from its out[].
data output_assignments(const Program& program, const CppPrinter& printer, const Syntax& syntax, int size, int cols,
                        bool symmetric, bool zeros) {
  data assignments{data::type::list};
  std::vector<bool> written(size, false);
  const auto assign = [&](int index, const std::string& expr) {
    data a;
    a.set("index", std::to_string(index));
    a.set("expr", expr);
    assignments.push_back(a);
    written[index] = true;
  };
  for (const auto& o : program.outputs()) {
    assign(o.index, printer.output(o));
    const int i = o.index / cols, j = o.index % cols;
    if (symmetric && i != j) assign(j * cols + i, "out[" + std::to_string(o.index) + "]");
  }
  for (int k = 0; zeros && k < size; ++k)
    if (!written[k]) assign(k, syntax.constant(0));
  return assignments;
}

std::string summary_text(const OpCount& ops, int trig, int temps, const std::string& tail) {
  std::ostringstream summary;
  summary << ops.total() << " operations (" << ops.adds << " add, " << ops.muls << " mul, " << ops.divs
          << " div, " << ops.other << " abs), " << trig << " sin/cos, " << temps << " temporaries, " << tail;
  return summary.str();
}

// The statements after the temporaries of a fused function: `const T lhs = expr;` (constant),
// `T lhs = expr;` (variable) or `lhs op expr;`.
class Statements {
 public:
  void add(const std::string& kind, const std::string& lhs, const std::string& op, const std::string& expr) {
    lines_.push_back({false, kind, lhs, op, expr, indent_});
  }
  // A line as it is (a declaration of arrays, a loop's head or end).
  void raw(const std::string& line) { lines_.push_back({true, "", line, "", "", indent_}); }
  // The statements after open() and before close() are a loop's body.
  void open(const std::string& head) { raw(head), indent_ += "  "; }
  void close() { indent_.resize(indent_.size() - 2), raw("}"); }
  // Another list's statements, at this one's indentation.
  void append(const Statements& other) {
    for (Line line : other.lines_) line.indent = indent_ + line.indent, lines_.push_back(line);
  }
  data list() const {
    data list{data::type::list};
    for (const Line& line : lines_) {
      data s;
      s.set("indent", line.indent);
      if (line.raw) {
        s.set("raw", line.lhs);
      } else {
        s.set("raw", false);
        s.set("const", line.kind == "const");
        s.set("var", line.kind == "var");
        s.set("lhs", line.lhs);
        s.set("op", line.op);
        s.set("expr", line.expr);
      }
      list.push_back(s);
    }
    return list;
  }

 private:
  struct Line {
    bool raw;
    std::string kind, lhs, op, expr, indent;
  };
  std::vector<Line> lines_;
  std::string indent_;
};

data names(const std::vector<std::string>& v) {
  data list{data::type::list};
  for (size_t i = 0; i < v.size(); ++i) {
    data d;
    d.set("name", v[i]);
    d.set("last", i + 1 == v.size());
    list.push_back(d);
  }
  return list;
}

// The headers are templated on float too: a constant the derivation produced (a product of
// parameters, each within float's range) must be within it as well, or T(c) is inf in float.
void require_float_range(const Program& program, const std::string& file, const std::string& function) {
  for (const ProgramNode& n : program.nodes()) {
    const bool has_value = n.op == ProgramNode::Op::Const || n.op == ProgramNode::Op::Mul;
    if (has_value && std::abs(n.value) > std::numeric_limits<float>::max())
      throw InputError(file + ": " + function + " has the derived constant " + number(n.value) +
                       ", beyond float's range (3.4e38), and the generated code runs in float too: rescale the "
                       "parameters (units)");
  }
}

std::string base_name(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

}  // namespace

std::string generated_name(const Model& model, const RuleSet& rules, bool runtime_parameters) {
  return model.name + "_" + model.variant + "_" + rules.identifier() + "_" + model.parameter_set.name +
         (runtime_parameters ? "_runtime" : "");
}

std::string generated_name(const Derivation& d, bool runtime_parameters) {
  return generated_name(*d.model, d.rules, runtime_parameters);
}

std::vector<std::string> generated_files(const std::string& name, Language language) {
  if (language == Language::C) return {name + ".h", name + ".c"};
  return {name + ".hpp"};
}

Language parse_language(const std::string& name) {
  if (name == "cpp") return Language::Cpp;
  if (name == "c") return Language::C;
  throw InputError("--language: '" + name + "' is not a language ttgen emits: expected cpp (a C++ header) or c (C99 .h + .c)");
}

namespace {

// dynamics, inverse_dynamics and forward_dynamics: programs combined from the equations' own
// (M, f, d and the bias C qd + g), so one CSE runs over all their outputs and nothing is expanded
// again. The exact model's bias and inverse dynamics come from the Newton-Euler pass; the
// rule-rewritten models' from C qd + g.
struct Fused {
  data functions{data::type::list};
  std::vector<EmittedFunction> emitted;
};

struct NewtonEulerPrograms {
  OutlinedProgram mass;  // M by composite rigid bodies, repeated subtrees outlined
  OutlinedProgram bias;  // C qd + g by Newton-Euler, repeated subtrees outlined
  Program tau;           // M qdd + C qd + g
};

// The call sites of the outlined programs' calls in a function whose program has their inputs at
// `first_input` on, part after part; `source` says where each input comes from.
struct CallInput {
  const OutlinedProgram* part;
  int index;  // the part's output index
};

std::vector<CallSite> call_sites(const std::vector<const OutlinedProgram*>& parts, const Syntax& syntax, int first_input,
                                 std::map<int, CallInput>& source) {
  std::vector<CallSite> sites;
  int next = first_input;
  for (const OutlinedProgram* part : parts) {
    const size_t first_site = sites.size();
    for (const auto& sub : part->subtrees) {
      CallSite site;
      site.function = (syntax.c ? syntax.prefix + "_" : "") + sub.function;
      site.lanes_type = site.function + "_lanes" + (syntax.c ? "" : "<T>");
      site.variable = lanes_variable(sub);
      site.inputs.resize(sub.lanes);
      sites.push_back(site);
    }
    int local = part->first_call_input;
    for (const auto& call : part->calls) {
      CallSite& site = sites[first_site + call.subtree];
      for (size_t i = 0; i < call.inputs.size(); ++i) {
        source[next] = {part, local++};
        site.inputs[call.lane].push_back(next++);
      }
      for (const auto& o : call.outputs) site.outputs.push_back(o.get_name());
    }
  }
  return sites;
}

// The operations a function runs: its own program's and its calls' helpers'.
OpCount with_calls(OpCount ops, const std::vector<const OutlinedProgram*>& parts) {
  for (const OutlinedProgram* part : parts)
    for (const auto& call : part->calls) ops += part->subtrees[call.subtree].program.op_count();
  return ops;
}

data helper_functions(const Model& model, const std::vector<const OutlinedProgram*>& parts, const Syntax& syntax,
                      bool runtime, const std::set<std::string>& param_names) {
  data helpers{data::type::list};
  for (const OutlinedProgram* part : parts) {
    for (size_t g = 0; g < part->subtrees.size(); ++g) {
      const auto& sub = part->subtrees[g];
      std::vector<std::string> bodies, members;
      for (int b : sub.bodies) bodies.push_back(model.bodies[b].name);
      int inputs = 0, outputs = 0;  // every call of a helper passes all its inputs and reads all its outputs
      for (const auto& call : part->calls)
        if (call.subtree == static_cast<int>(g)) {
          members.push_back(model.bodies[call.root].name);
          inputs = static_cast<int>(call.inputs.size());
          outputs = static_cast<int>(call.outputs.size());
        }
      CppPrinter printer(sub.program, runtime, param_names, syntax);
      const FunctionBody body = program_body(sub.program, printer, model, syntax);
      data fn;
      fn.set("name", (syntax.c ? syntax.prefix + "_" : "") + sub.function);
      fn.set("doc", "One subtree (" + join(bodies, ", ") + "), written for the first and run for " + join(members, ", ") +
                        " side by side, one lane each (lane = the index in in[i][lane] and out[i][lane]). " + sub.doc);
      fn.set("op_summary", summary_text(sub.program.op_count(), 0, body.temps, std::to_string(outputs) + " outputs, per lane"));
      fn.set("lanes", std::to_string(sub.lanes));
      fn.set("in_size", std::to_string(inputs));
      fn.set("out_size", std::to_string(outputs));
      body.set_on(fn);
      fn.set("assignments", output_assignments(sub.program, printer, syntax, outputs, outputs, false, false));
      helpers.push_back(fn);
    }
  }
  return helpers;
}

std::string calls_text(const std::vector<CallSite>& calls) {
  std::string t;
  for (const CallSite& c : calls)
    t += ", " + c.function + " over " + std::to_string(c.inputs.size()) + " lanes (counted in)";
  return t;
}

// forward_dynamics's lane blocks. Where M is outlined (composite_mass_matrix_outlined), each
// repeated subtree's members are lanes whose coordinates couple in M only among themselves and to
// coordinates outside every lane (the root's: the base's). Their blocks are eliminated side by
// side, one loop over the lanes that the compiler vectorizes, before the root's; what they leave
// the root (the Schur complement's terms, the right-hand side's) is summed over the lanes.
struct LaneBlock {
  std::string name;                  // subtree<g>: the prefix of its arrays
  std::vector<std::string> members;  // the members' root bodies
  Lanes lanes;                       // per lane, its coordinates in the helper's order
};

// The blocks, or none where M's pattern couples two lanes (it does not on a tree, but the check is
// cheap and the flat factorization is always right).
std::vector<LaneBlock> lane_blocks(const Model& model, const OutlinedProgram& mass, const std::vector<std::vector<bool>>& nz) {
  const int n = model.size();
  std::vector<LaneBlock> blocks;
  std::vector<std::pair<int, int>> lane_of(n, {-1, -1});  // a coordinate's (block, lane), or none
  for (const auto& sub : mass.subtrees) {
    LaneBlock b;
    b.name = sub.function.substr(0, sub.function.find('_'));
    b.lanes.resize(sub.lanes);
    blocks.push_back(b);
  }
  for (const auto& call : mass.calls) {
    LaneBlock& b = blocks[call.subtree];
    b.lanes[call.lane] = call.coordinates;
    b.members.push_back(model.bodies[call.root].name);
    for (int c : call.coordinates) lane_of[c] = {call.subtree, call.lane};
  }
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (nz[i][j] && lane_of[i].first >= 0 && lane_of[j].first >= 0 && lane_of[i] != lane_of[j]) return {};
  return blocks;
}

std::string blocks_text(const std::vector<LaneBlock>& blocks) {
  std::string t;
  for (const LaneBlock& b : blocks)
    t += ", the blocks of " + std::to_string(b.lanes.size()) + " lanes of " + std::to_string(b.lanes[0].size()) +
         " coordinates side by side";
  return t;
}

// The suffix of an entry's variables: a_i_j, l_i_j.
std::string entry(int i, int j) { return std::to_string(i) + "_" + std::to_string(j); }

// Eliminations as statements: those of a block (its first lane's, in the loop over its lanes) and
// the root's alike, each entry in its variable a_i_j, 1/d_k in inv_d_k and L's entries in l_k_c.
// A fill-in entry's first value declares its variable.
void print_steps(const std::vector<FactorPlan::Step>& steps, const Syntax& syntax, Statements& st) {
  for (const FactorPlan::Step& step : steps) {
    const int k = step.pivot;
    const std::string inv_d = "inv_d_" + std::to_string(k);
    st.add("const", inv_d, "=", syntax.constant(1) + "/a_" + entry(k, k));
    for (int c : step.columns) st.add("const", "l_" + entry(k, c), "=", "a_" + entry(k, c) + "*" + inv_d);
    for (const FactorPlan::Update& u : step.updates) {
      const std::string term = "l_" + entry(k, u.i) + "*a_" + entry(k, u.j);
      if (u.fill) st.add("var", "a_" + entry(u.i, u.j), "=", "-" + term);
      else st.add("", "a_" + entry(u.i, u.j), "-=", term);
    }
  }
}

// The factorization and the solves of forward_dynamics (the plan's, factor_plan.hpp), as statements
// after its program's temporaries: M's entries and h (the root's as variables a_i_j and constants
// h_i, the lanes' into their blocks), each block's lanes eliminated in a loop over them, the
// root's, then L^T z = tau - h (the lanes' rows, then the root's from the last up) and
// L qdd = D^-1 z (the root's from the first down, then the lanes').
void print_factorization(const FactorPlan& plan, const std::vector<LaneBlock>& blocks, const Program& full,
                         const CppPrinter& printer, const Syntax& syntax, const std::vector<bool>& has_h,
                         int first_call_input, Statements& st) {
  const int n = static_cast<int>(plan.places.size());
  const auto str = [](size_t k) { return std::to_string(k); };
  const auto sum = [](const std::vector<std::string>& terms) { return join(terms, " + "); };
  const auto in_root = [&](int c) { return plan.places[c].block < 0; };
  const auto array = [&](int g, const std::string& what, size_t slot, const std::string& lane) {
    return blocks[g].name + "_" + what + "[" + str(slot) + "][" + lane + "]";
  };
  // A block's inputs <name>_block[slot][lane]: its entries, then the right-hand side tau - h of
  // each coordinate. In its loops they are named as its first lane's entries.
  const auto rhs_slot = [&](int g, int place) { return static_cast<int>(plan.blocks[g].entries.size()) + place; };
  for (size_t g = 0; g < blocks.size(); ++g) {
    const FactorPlan::Block& b = plan.blocks[g];
    st.raw(syntax.lanes_array(blocks[g].name + "_block[" + str(rhs_slot(g, b.lane_size())) + "][" + str(b.lane_count()) + "]"));
  }

  // M's entries and h (a lane's own structural zeros as zeros).
  if (!blocks.empty())
    st.raw("// M's entries and h: the base's as a_i_j and h_i, each lane's entries and tau - h into its block "
           "(the loop below names the slots)");
  std::set<std::pair<int, int>> stored;  // (coordinate, slot)
  const auto store = [&](int c, int slot, const std::string& e) {
    st.add("", array(plan.places[c].block, "block", slot, str(plan.places[c].lane)), "=", e);
    stored.insert({c, slot});
  };
  for (const auto& o : full.outputs()) {
    if (o.index >= first_call_input) continue;
    if (o.index >= n * n) {
      const int k = o.index - n * n;
      if (in_root(k)) st.add("const", "h_" + str(k), "=", printer.output(o));
      else store(k, rhs_slot(plan.places[k].block, plan.places[k].index), "tau[" + str(k) + "] - (" + printer.output(o) + ")");
      continue;
    }
    int i = o.index % n, j = o.index / n;  // i >= j
    if (in_root(i) && in_root(j)) {
      st.add("var", "a_" + entry(i, j), "=", printer.output(o));
      continue;
    }
    if (in_root(i) || (!in_root(j) && plan.places[j].index > plan.places[i].index)) std::swap(i, j);  // i in a lane, after j
    const auto& entries = plan.blocks[plan.places[i].block].entries;
    const auto slot = std::find(entries.begin(), entries.end(), std::pair{plan.in_first_lane(i), plan.in_first_lane(j)});
    store(i, static_cast<int>(slot - entries.begin()), printer.output(o));
  }
  for (size_t g = 0; g < blocks.size(); ++g) {
    const FactorPlan::Block& b = plan.blocks[g];
    for (const auto& lane : b.lanes)
      for (int slot = 0; slot < rhs_slot(g, b.lane_size()); ++slot) {
        const bool rhs = slot >= rhs_slot(g, 0);
        const int c = lane[rhs ? slot - rhs_slot(g, 0) : plan.places[b.entries[slot].first].index];
        if (!stored.count({c, slot})) store(c, slot, rhs ? "tau[" + str(c) + "]" : syntax.constant(0));
      }
  }

  // Each block's lanes, side by side: its rows eliminated, their z; what they leave the root's
  // entries and right-hand side goes to <name>_schur[][lane] and <name>_rhs[][lane], and inv_d,
  // L's rows and z to <name>_factor[][lane] for the second loop.
  std::vector<std::vector<std::string>> kept(blocks.size());
  for (size_t g = 0; g < blocks.size(); ++g) {
    const int G = static_cast<int>(g);
    const FactorPlan::Block& b = plan.blocks[g];
    const std::vector<int>& first = b.lanes[0];
    Statements body;  // the loop's statements, emitted after its outputs are declared
    for (size_t e = 0; e < b.entries.size(); ++e)
      body.add("var", "a_" + entry(b.entries[e].first, b.entries[e].second), "=", array(G, "block", e, "lane"));
    print_steps(b.steps, syntax, body);
    for (const FactorPlan::Step& step : b.steps) {
      kept[g].push_back("inv_d_" + str(step.pivot));
      for (int c : step.columns) kept[g].push_back("l_" + entry(step.pivot, c));
    }
    for (int row = b.lane_size() - 1; row >= 0; --row) {
      std::string e = array(G, "block", rhs_slot(G, row), "lane");
      for (int i = row + 1; i < b.lane_size(); ++i)
        if (plan.l[first[i]][first[row]]) e += " - l_" + entry(first[i], first[row]) + "*z_" + str(first[i]);
      body.add("const", "z_" + str(first[row]), "=", e);
      kept[g].push_back("z_" + str(first[row]));
    }
    for (size_t s = 0; s < b.schur.size(); ++s) {
      std::vector<std::string> terms;
      for (int k : b.schur[s].pivots) terms.push_back("l_" + entry(k, b.schur[s].i) + "*a_" + entry(k, b.schur[s].j));
      body.add("", array(G, "schur", s, "lane"), "=", sum(terms));
    }
    for (size_t ri = 0; ri < b.root.size(); ++ri) {
      std::vector<std::string> terms;
      for (int row = 0; row < b.lane_size(); ++row)
        if (plan.l[first[row]][b.root[ri]]) terms.push_back("l_" + entry(first[row], b.root[ri]) + "*z_" + str(first[row]));
      body.add("", array(G, "rhs", ri, "lane"), "=", terms.empty() ? syntax.constant(0) : sum(terms));
    }
    for (size_t e = 0; e < kept[g].size(); ++e) body.add("", array(G, "factor", e, "lane"), "=", kept[g][e]);
    const std::string L = str(b.lane_count());
    // The loop's outputs (a block with no root coordinate leaves the root nothing).
    for (const auto& [what, size] : {std::pair<std::string, size_t>{"schur", b.schur.size()}, {"rhs", b.root.size()},
                                     {"factor", kept[g].size()}})
      if (size > 0) st.raw(syntax.lanes_array(blocks[g].name + "_" + what + "[" + str(size) + "][" + L + "]"));
    st.open("for (int lane = 0; lane < " + L + "; ++lane) {  // the blocks of " + join(blocks[g].members, ", ") +
            " side by side, written for the first");
    st.append(body);
    st.close();
  }

  // The root's entries less the lanes' terms, then its own elimination.
  if (!blocks.empty()) st.raw("// The base's block less the lanes' terms, then its own factorization and solves");
  const auto lanes_sum = [&](int g, const std::string& what, size_t slot) {
    std::vector<std::string> terms;
    for (int lane = 0; lane < plan.blocks[g].lane_count(); ++lane) terms.push_back(array(g, what, slot, str(lane)));
    return terms.size() > 1 ? "(" + sum(terms) + ")" : sum(terms);
  };
  for (size_t g = 0; g < blocks.size(); ++g)
    for (size_t s = 0; s < plan.blocks[g].schur.size(); ++s) {
      const FactorPlan::SchurEntry& e = plan.blocks[g].schur[s];
      const std::string terms = lanes_sum(static_cast<int>(g), "schur", s);
      if (e.fill) st.add("var", "a_" + entry(e.i, e.j), "=", "-" + terms);
      else st.add("", "a_" + entry(e.i, e.j), "-=", terms);
    }
  print_steps(plan.root_steps, syntax, st);
  // The solves: the root's z (the lanes' terms of its right-hand side summed), its qdd, then the
  // lanes' qdd side by side.
  for (auto kt = plan.root.rbegin(); kt != plan.root.rend(); ++kt) {
    const int k = *kt;
    std::string e = "tau[" + str(k) + "]";
    if (has_h[k]) e += " - h_" + str(k);
    for (size_t g = 0; g < blocks.size(); ++g) {
      const auto& r = plan.blocks[g].root;
      const auto it = std::find(r.begin(), r.end(), k);
      if (it != r.end()) e += " - " + lanes_sum(static_cast<int>(g), "rhs", it - r.begin());
    }
    for (int i : plan.root)
      if (i > k && plan.l[i][k]) e += " - l_" + entry(i, k) + "*z_" + str(i);
    st.add("const", "z_" + str(k), "=", e);
  }
  for (int k : plan.root) {
    std::string e = "z_" + str(k) + "*inv_d_" + str(k);
    for (int i : plan.root)
      if (i < k && plan.l[k][i]) e += " - l_" + entry(k, i) + "*qdd[" + str(i) + "]";
    st.add("", "qdd[" + str(k) + "]", "=", e);
  }
  for (size_t g = 0; g < blocks.size(); ++g) {
    const int G = static_cast<int>(g);
    const FactorPlan::Block& b = plan.blocks[g];
    const std::vector<int>& first = b.lanes[0];
    const std::string L = str(b.lane_count());
    st.raw(syntax.lanes_array(blocks[g].name + "_qdd[" + str(b.lane_size()) + "][" + L + "]"));
    st.open("for (int lane = 0; lane < " + L + "; ++lane) {  // the lanes' qdd from the base's");
    for (size_t e = 0; e < kept[g].size(); ++e) st.add("const", kept[g][e], "=", array(G, "factor", e, "lane"));
    for (int row = 0; row < b.lane_size(); ++row) {
      const int k = first[row];
      std::string e = "z_" + str(k) + "*inv_d_" + str(k);
      for (int r : b.root)
        if (plan.l[k][r]) e += " - l_" + entry(k, r) + "*qdd[" + str(r) + "]";
      for (int i = 0; i < row; ++i)
        if (plan.l[k][first[i]]) e += " - l_" + entry(k, first[i]) + "*" + array(G, "qdd", i, "lane");
      st.add("", array(G, "qdd", row, "lane"), "=", e);
    }
    st.close();
    for (int lane = 0; lane < b.lane_count(); ++lane)
      for (int row = 0; row < b.lane_size(); ++row)
        st.add("", "qdd[" + str(b.lanes[lane][row]) + "]", "=", array(G, "qdd", row, str(lane)));
  }
}

Fused fused_functions(const Model& model, const std::vector<Program>& programs, const NewtonEulerPrograms* ne,
                      const Syntax& syntax, bool runtime, const std::set<std::string>& param_names) {
  const int n = model.size();
  // The exact model's M with repeated subtrees: composite rigid bodies, those subtrees outlined.
  const bool outlined_mass = ne && !ne->mass.calls.empty();
  const Program &M = outlined_mass ? ne->mass.main : programs[0], &Cqd = programs[2], &f = programs[3],
                &dr = programs[4], &g = programs[5];
  std::vector<Program::Sum> dyn_sums, full_sums, tau_sums;
  for (int i = 0; i < n; ++i)
    for (int j = i; j < n; ++j) {
      dyn_sums.push_back({i * n + j, {{&M, i * n + j}}});
      full_sums.push_back({i * n + j, {{&M, i * n + j}}});
    }
  for (int i = 0; i < n; ++i) {
    if (ne) {
      dyn_sums.push_back({n * n + i, {{&ne->bias.main, i}}});
      full_sums.push_back({n * n + i, {{&ne->bias.main, i}, {&f, i}, {&dr, i}}});
      tau_sums.push_back({i, {{&ne->tau, i}, {&f, i}, {&dr, i}}});
    } else {
      dyn_sums.push_back({n * n + i, {{&Cqd, i}, {&g, i}}});
      full_sums.push_back({n * n + i, {{&Cqd, i}, {&f, i}, {&dr, i}, {&g, i}}});
    }
  }
  // The calls' inputs, after M and the bias: M's, then the bias's.
  const int first_call_input = n * n + n;
  std::vector<const OutlinedProgram*> outlined;
  if (outlined_mass) outlined.push_back(&ne->mass);
  if (ne) outlined.push_back(&ne->bias);
  std::map<int, CallInput> source;
  const std::vector<CallSite> calls = call_sites(outlined, syntax, first_call_input, source);
  for (const auto& [index, from] : source) {
    dyn_sums.push_back({index, {{&from.part->main, from.index}}});
    full_sums.push_back({index, {{&from.part->main, from.index}}});
  }
  const Program dyn = Program::combine(dyn_sums), full = Program::combine(full_sums);
  const std::string I = std::to_string(n);
  const auto at = [](int i, int j) { return std::to_string(i) + "_" + std::to_string(j); };
  Fused result;
  const auto add = [&](const std::string& name, const std::string& doc, const std::vector<std::string>& inputs,
                       const std::vector<std::string>& outputs, const FunctionBody& body, const Statements& st,
                       OpCount ops, const std::string& tail) {
    data fn;
    fn.set("name", name);
    fn.set("doc", doc);
    fn.set("op_summary", summary_text(ops, body.trig, body.temps, tail));
    fn.set("inputs", names(inputs));
    fn.set("outputs", names(outputs));
    body.set_on(fn);
    fn.set("statements", st.list());
    result.functions.push_back(fn);
    result.emitted.push_back({name, ops, body.temps, body.trig});
  };

  {  // dynamics: M and bias = C qd + g
    CppPrinter printer(dyn, runtime, param_names, syntax);
    const FunctionBody body = program_body(dyn, printer, model, syntax, calls);
    Statements st;
    std::vector<bool> written(n * n + n, false);
    for (const auto& o : dyn.outputs()) {
      if (o.index >= first_call_input) continue;
      const int i = o.index / n, j = o.index % n;
      st.add("", o.index < n * n ? "M[" + std::to_string(o.index) + "]" : "bias[" + std::to_string(o.index - n * n) + "]",
             "=", printer.output(o));
      written[o.index] = true;
      if (o.index < n * n && i != j) {  // the mirror right after: the value is still in a register
        st.add("", "M[" + std::to_string(j * n + i) + "]", "=", "M[" + std::to_string(o.index) + "]");
        written[j * n + i] = true;
      }
    }
    for (int k = 0; k < n * n + n; ++k)  // the structural zeros, one store each
      if (!written[k])
        st.add("", k < n * n ? "M[" + std::to_string(k) + "]" : "bias[" + std::to_string(k - n * n) + "]", "=",
               syntax.constant(0));
    add("dynamics",
        "M(q) (row-major n x n) and bias = C(q, qd) qd + g(q) (MuJoCo's qfrc_bias) in one pass: one CSE over both",
        {"q", "qd"}, {"M", "bias"}, body, st, with_calls(dyn.op_count(), outlined),
        std::to_string(std::count_if(dyn.outputs().begin(), dyn.outputs().end(),
                                     [&](const ProgramOutput& o) { return o.index < first_call_input; })) +
            " nonzero entries" + calls_text(calls));
  }

  // The nonzero pattern of M (upper outputs mirrored) and of h = C qd + f + d + g.
  std::vector<std::vector<bool>> nz(n, std::vector<bool>(n, false));
  std::vector<bool> has_h(n, false);
  for (const auto& o : full.outputs()) {
    if (o.index < n * n) nz[o.index / n][o.index % n] = nz[o.index % n][o.index / n] = true;
    else if (o.index < first_call_input) has_h[o.index - n * n] = true;
  }
  const std::string h_doc = "h = C(q, qd) qd + f(q, qd) + d(q, qd) + g(q)";

  if (ne) {  // inverse_dynamics: the Newton-Euler pass with qdd, plus f + d
    const Program inv = Program::combine(tau_sums);
    CppPrinter printer(inv, runtime, param_names, syntax);
    const FunctionBody body = program_body(inv, printer, model, syntax);
    Statements st;
    std::vector<bool> written(n, false);
    for (const auto& o : inv.outputs()) {
      st.add("", "tau[" + std::to_string(o.index) + "]", "=", printer.output(o));
      written[o.index] = true;
    }
    for (int i = 0; i < n; ++i)
      if (!written[i]) st.add("", "tau[" + std::to_string(i) + "]", "=", syntax.constant(0));
    add("inverse_dynamics",
        "tau = M(q) qdd + " + h_doc.substr(4) + " by the recursive Newton-Euler algorithm over the body tree",
        {"q", "qd", "qdd"}, {"tau"}, body, st, inv.op_count(),
        std::to_string(inv.outputs().size()) + " nonzero entries");
  } else {  // inverse_dynamics: tau = M qdd + h
    CppPrinter printer(full, runtime, param_names, syntax);
    const FunctionBody body = program_body(full, printer, model, syntax);
    Statements st;
    for (const auto& o : full.outputs())
      st.add("const", o.index < n * n ? "m_" + at(o.index / n, o.index % n) : "h_" + std::to_string(o.index - n * n), "=",
             printer.output(o));
    OpCount ops = full.op_count();
    for (int i = 0; i < n; ++i) {
      std::vector<std::string> terms;
      if (has_h[i]) terms.push_back("h_" + std::to_string(i));
      for (int j = 0; j < n; ++j)
        if (nz[i][j]) {
          terms.push_back("m_" + at(std::min(i, j), std::max(i, j)) + "*qdd[" + std::to_string(j) + "]");
          ++ops.muls;
        }
      const std::string e = join(terms, " + ");
      ops.adds += terms.empty() ? 0 : static_cast<long>(terms.size()) - 1;
      st.add("", "tau[" + std::to_string(i) + "]", "=", e.empty() ? syntax.constant(0) : e);
    }
    add("inverse_dynamics", "tau = M(q) qdd + " + h_doc.substr(4) + " (structural zeros of M skipped)",
        {"q", "qd", "qdd"}, {"tau"}, body, st, ops,
        std::to_string(full.outputs().size()) + " nonzero entries of M and h");
  }

  {  // forward_dynamics: LDL^T of M over its nonzeros, then the two triangular solves
    CppPrinter printer(full, runtime, param_names, syntax);
    const FunctionBody body = program_body(full, printer, model, syntax, calls);
    Statements st;
    OpCount ops = with_calls(full.op_count(), outlined);
    const std::vector<LaneBlock> blocks = outlined_mass ? lane_blocks(model, ne->mass, nz) : std::vector<LaneBlock>{};
    std::vector<Lanes> lanes;
    for (const LaneBlock& b : blocks) lanes.push_back(b.lanes);
    const FactorPlan plan = plan_factorization(nz, has_h, lanes);
    print_factorization(plan, blocks, full, printer, syntax, has_h, first_call_input, st);
    ops += plan.factorization;
    ops += plan.solves;
    add("forward_dynamics",
        "qdd solving M(q) qdd = tau - h, " + h_doc + ": M = L^T D L unrolled over M's structural nonzeros (" +
            (blocks.empty() ? "" : "the repeated subtrees' blocks first, side by side, then ") +
            "the last coordinate eliminated first, as MuJoCo's mj_factorM), then two triangular solves",
        {"q", "qd", "tau"}, {"qdd"}, body, st, ops,
        std::to_string(plan.l_count()) + " off-diagonal factor entries, " + std::to_string(plan.fill.size()) + " fill-in" +
            calls_text(calls) + blocks_text(blocks));
  }
  return result;
}

mustache load_template(const std::string& dir, const std::string& file) {
  const std::string path = dir + "/" + file;
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the template");
  std::ostringstream os;
  os << in.rdbuf();
  mustache tmpl(os.str());
  if (!tmpl.is_valid()) throw InputError(path + ": template error: " + tmpl.error_message());
  return tmpl;
}

std::string render_template(const std::string& dir, const std::string& file, const data& ctx) {
  mustache tmpl = load_template(dir, file);
  const std::string text = tmpl.render(ctx);
  // A template can come from the user (--templates): a broken one is bad input, named by its path.
  if (!tmpl.is_valid()) throw InputError(dir + "/" + file + ": template error: " + tmpl.error_message());
  return text;
}

}  // namespace

EmitResult render(const Derivation& d, const EmitOptions& options) {
  const Model& model = *d.model;
  const int n = model.size();
  EmitResult result;
  const std::string ns = generated_name(d, options.runtime_parameters);
  const bool c = options.language == Language::C;
  result.file_name = ns + (c ? ".h" : ".hpp");
  if (c) result.source_name = ns + ".c";
  Syntax syntax;
  syntax.c = c;
  syntax.prefix = ns;

  // Baked: the derivation's compiled programs (values folded in). Run time: the free parameters
  // stay symbols, read from the Params struct.
  const std::vector<std::string> free = model.free_parameters();
  const std::set<std::string> param_names(free.begin(), free.end());

  data functions{data::type::list};
  const std::vector<EquationOutputs> outputs = equation_outputs(d);
  // The exact model keeps its tree structure (compile_outputs): the bias and the inverse dynamics
  // come from Newton-Euler as well.
  const bool tree = is_exact(d);
  const GiNaC::exmap constants = options.runtime_parameters ? GiNaC::exmap{} : model.parameter_values();
  std::vector<std::string> methods = d.methods;
  const std::vector<Program> programs = options.runtime_parameters ? compile_outputs(d, {}, methods) : d.compiled;
  std::optional<NewtonEulerPrograms> ne;
  std::vector<std::string> docs;
  for (size_t k = 0; k < outputs.size(); ++k) docs.push_back(outputs[k].doc + methods[k]);
  if (tree) {
    progress::stage("Newton-Euler passes for the fused functions");
    ne = NewtonEulerPrograms{composite_mass_matrix_outlined(model, d.kinematics, constants),
                             newton_euler_outlined(model, d.kinematics, {false, true}, constants),
                             newton_euler(model, d.kinematics, {true, true}, constants)};
    require_float_range(ne->tau, model.file, "inverse_dynamics");
  }
  for (size_t f_index = 0; f_index < outputs.size(); ++f_index) {
    const EquationOutputs& out = outputs[f_index];
    progress::stage("emitting " + out.name);
    const Program& program = programs[f_index];
    require_float_range(program, model.file, out.name);
    CppPrinter printer(program, options.runtime_parameters, param_names, syntax);
    const FunctionBody body = program_body(program, printer, model, syntax);
    const data assignments = output_assignments(program, printer, syntax, out.rows * out.cols, out.cols, out.symmetric, true);
    const OpCount ops = program.op_count();
    data f;
    f.set("name", out.name);
    f.set("doc", docs[f_index]);
    f.set("op_summary", summary_text(ops, body.trig, body.temps, std::to_string(program.outputs().size()) + " nonzero entries"));
    f.set("out_size", std::to_string(out.rows * out.cols));
    body.set_on(f);
    f.set("assignments", assignments);
    functions.push_back(f);
    result.functions.push_back({out.name, ops, body.temps, body.trig});
  }
  if (ne)  // after the equations' own functions, so that a constant beyond float is named by the first
    for (const OutlinedProgram* part : {&ne->mass, &ne->bias}) {
      require_float_range(part->main, model.file, "dynamics");
      for (const auto& sub : part->subtrees) require_float_range(sub.program, model.file, "dynamics");
    }
  progress::stage("emitting dynamics, inverse_dynamics and forward_dynamics");
  Fused fused = fused_functions(model, programs, ne ? &*ne : nullptr, syntax, options.runtime_parameters, param_names);
  result.functions.insert(result.functions.end(), fused.emitted.begin(), fused.emitted.end());

  data coordinates{data::type::list};
  for (int k = 0; k < n; ++k) {
    data co;
    co.set("name", model.coordinates[k].name);
    co.set("index", std::to_string(k));
    co.set("last", k + 1 == n);
    coordinates.push_back(co);
  }
  // Every parameter of the set (structural zeros too), for code that needs a value itself.
  data set_values{data::type::list};
  for (const auto& name : model.parameter_order) {
    data p;
    p.set("name", name);
    p.set("value", number(model.parameter_set.values.at(name)));
    set_values.push_back(p);
  }
  data torque_limits{data::type::list};
  for (int k = 0; k < n; ++k) {
    const Coordinate& c = model.coordinates[k];
    data l;
    l.set("value", c.torque_limit.empty() ? "kNoLimit" : "ParameterSet::" + c.torque_limit);
    l.set("c_value", c.torque_limit.empty() ? "HUGE_VAL" : Syntax::upper(ns) + "_P_" + c.torque_limit);
    l.set("name", c.name);
    l.set("last", k + 1 == n);
    torque_limits.push_back(l);
  }
  data parameters{data::type::list};
  for (size_t k = 0; k < free.size(); ++k) {
    data p;
    p.set("name", free[k]);
    p.set("value", number(model.parameter_set.values.at(free[k])));
    p.set("last", k + 1 == free.size());
    parameters.push_back(p);
  }

  data ctx;
  ctx.set("file_name", result.file_name);
  ctx.set("source_name", result.source_name);
  ctx.set("generator", kGeneratorVersion);
  ctx.set("command", options.command);
  ctx.set("model_file", base_name(model.file));
  ctx.set("model_hash", model.file_hash);
  ctx.set("variant", model.variant);
  ctx.set("rules", d.rules.name);
  ctx.set("params", model.parameter_set.name);
  ctx.set("namespace", ns);
  ctx.set("prefix", ns);
  ctx.set("guard", Syntax::upper(ns) + "_H");
  ctx.set("prefix_upper", Syntax::upper(ns));
  ctx.set("size", std::to_string(n));
  ctx.set("coordinates", coordinates);
  ctx.set("functions", functions);
  ctx.set("dynamics_functions", fused.functions);
  ctx.set("helper_functions", ne ? helper_functions(model, {&ne->mass, &ne->bias}, syntax, options.runtime_parameters, param_names)
                                 : data{data::type::list});
  ctx.set("parameters", parameters);
  ctx.set("set_values", set_values);
  ctx.set("torque_limits", torque_limits);
  if (options.runtime_parameters) ctx.set("runtime", true);
  else ctx.set("runtime", false);

  if (c) {
    result.text = render_template(options.template_dir, "dynamics.h.mustache", ctx);
    result.source_text = render_template(options.template_dir, "dynamics.c.mustache", ctx);
  } else {
    result.text = render_template(options.template_dir, "dynamics.hpp.mustache", ctx);
  }
  return result;
}

std::string find_template_dir(const std::string& flag) {
  if (!flag.empty()) return flag;
  char exe[4096];
  const ssize_t n = ::readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n > 0) {
    std::string dir(exe, static_cast<size_t>(n));
    dir = dir.substr(0, dir.find_last_of('/'));  // <prefix>/bin
    const std::string installed = dir.substr(0, dir.find_last_of('/')) + "/share/ttgen/templates";
    struct stat st{};
    if (stat((installed + "/dynamics.hpp.mustache").c_str(), &st) == 0) return installed;
  }
  return TTGEN_TEMPLATE_DIR;
}

void write_atomically(const std::string& path, const std::string& text) {
  struct stat st{};
  if (::stat(path.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) throw InputError(path + ": is a directory, expected the path of a file to write");
    std::ifstream old(path, std::ios::binary);
    std::ostringstream bytes;
    bytes << old.rdbuf();
    if (old && bytes.str() == text) return;
  }
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path + ": cannot write (does the output directory exist?)");
    out << text;
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      throw InputError(path + ": write failed");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw InputError(path + ": cannot rename the temporary file into place");
  }
}

}  // namespace ttgen
