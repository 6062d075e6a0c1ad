#include "emit.hpp"

#include <kainjow/mustache.hpp>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <unistd.h>

namespace ttgen {

const char* const kGeneratorVersion = "ttgen 0.1.0";

namespace {

using mustache = kainjow::mustache::mustache;
using data = kainjow::mustache::data;

// Shortest decimal that round-trips the double.
std::string number(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, r.ptr);
  return s;
}

// Prints a Program's nodes as C++ expressions over T. Temporaries print as their names;
// single-use nodes are inlined.
class CppPrinter {
 public:
  CppPrinter(const Program& p, bool runtime, const std::set<std::string>& params)
      : p_(p), runtime_(runtime), params_(params) {}

  std::string name(int node) const { return "t" + std::to_string(temp_index_.at(node)); }
  void declare(int node) { temp_index_[node] = static_cast<int>(temp_index_.size()); }
  bool declared(int node) const { return temp_index_.count(node) > 0; }

  std::string expr(int node, bool top = true) const {
    if (!top && declared(node)) return name(node);
    const ProgramNode& n = p_.nodes()[node];
    switch (n.op) {
      case ProgramNode::Op::Const: return constant(n.value);
      case ProgramNode::Op::Input: return (runtime_ && params_.count(n.name)) ? "p." + n.name : n.name;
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
        return n.exponent < 0 ? "T(1)/(" + s + ")" : s;
      }
      case ProgramNode::Op::Abs: return "std::abs(" + expr(n.args[0], false) + ")";
    }
    return "";
  }

 private:
  static std::string constant(double v) { return "T(" + number(v) + ")"; }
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
    if (n.value != 1.0) s = constant(n.value);
    for (int a : n.args) s += (s.empty() ? "" : "*") + factor(a);
    return s;
  }
  // A term of a sum (its sign is the sum's).
  std::string term(int node) const { return declared(node) ? name(node) : expr(node, false); }

  const Program& p_;
  bool runtime_;
  const std::set<std::string>& params_;
  std::map<int, int> temp_index_;
};

std::string read_template(const std::string& dir) {
  const std::string path = dir + "/dynamics.hpp.mustache";
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the template");
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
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

std::string generated_name(const Derivation& d, bool runtime_parameters) {
  return d.model->name + "_" + d.model->variant + "_" + d.rules.identifier() + "_" + d.model->parameter_set.name +
         (runtime_parameters ? "_runtime" : "");
}

EmitResult render(const Derivation& d, const EmitOptions& options) {
  const Model& model = *d.model;
  const int n = model.size();
  EmitResult result;
  const std::string ns = generated_name(d, options.runtime_parameters);
  result.file_name = ns + ".hpp";

  // Baked: the derivation's compiled programs (values folded in). Run time: the free parameters
  // stay symbols, read from the Params struct.
  const std::vector<std::string> free = model.free_parameters();
  const std::set<std::string> param_names(free.begin(), free.end());

  data functions{data::type::list};
  const std::vector<EquationOutputs> outputs = equation_outputs(d);
  for (size_t f_index = 0; f_index < outputs.size(); ++f_index) {
    const EquationOutputs& out = outputs[f_index];
    const Program program = options.runtime_parameters ? compile_output(out, {}) : d.compiled[f_index];
    require_float_range(program, model.file, out.name);
    CppPrinter printer(program, options.runtime_parameters, param_names);

    // Locals: speeds and sin/cos of the coordinates this function uses, each computed once.
    data locals{data::type::list};
    const std::vector<std::string> used = program.inputs();
    const std::set<std::string> used_set(used.begin(), used.end());
    int trig = 0;
    for (int k = 0; k < n; ++k) {
      const Coordinate& c = model.coordinates[k];
      const std::string idx = "k_" + c.name;
      const auto local = [&](const std::string& name, const std::string& value) {
        if (!used_set.count(name)) return;
        data l;
        l.set("name", name);
        l.set("value", value);
        locals.push_back(l);
      };
      local(c.q.get_name(), "q[" + idx + "]");
      local(c.qd.get_name(), "qd[" + idx + "]");
      if (used_set.count(c.s.get_name())) ++trig;
      if (used_set.count(c.c.get_name())) ++trig;
      local(c.s.get_name(), "std::sin(q[" + idx + "])");
      local(c.c.get_name(), "std::cos(q[" + idx + "])");
    }

    data temporaries{data::type::list};
    int temps = 0;
    for (size_t node = 0; node < program.nodes().size(); ++node) {
      if (!program.is_temporary(static_cast<int>(node))) continue;
      data t;
      const std::string text = printer.expr(static_cast<int>(node));
      printer.declare(static_cast<int>(node));
      t.set("name", printer.name(static_cast<int>(node)));
      t.set("expr", text);
      temporaries.push_back(t);
      ++temps;
    }
    data assignments{data::type::list};
    for (const auto& o : program.outputs()) {
      data a;
      a.set("index", std::to_string(o.index));
      const std::string text = printer.expr(o.node, false);
      const bool sum = program.nodes()[o.node].op == ProgramNode::Op::Add && !printer.declared(o.node);
      a.set("expr", o.sign > 0 ? text : (sum ? "-(" + text + ")" : "-" + text));
      assignments.push_back(a);
    }
    if (out.symmetric) {
      for (const auto& o : program.outputs()) {
        const int i = o.index / out.cols, j = o.index % out.cols;
        if (i == j) continue;
        data a;
        a.set("index", std::to_string(j * out.cols + i));
        a.set("expr", "out[" + std::to_string(o.index) + "]");
        assignments.push_back(a);
      }
    }
    const OpCount ops = program.op_count();
    std::ostringstream summary;
    summary << ops.total() << " operations (" << ops.adds << " add, " << ops.muls << " mul, " << ops.divs
            << " div, " << ops.other << " abs), " << trig << " sin/cos, " << temps << " temporaries, "
            << program.outputs().size() << " nonzero entries";
    data f;
    f.set("name", out.name);
    f.set("doc", out.doc);
    f.set("op_summary", summary.str());
    f.set("out_size", std::to_string(out.rows * out.cols));
    f.set("locals", locals);
    f.set("temporaries", temporaries);
    f.set("assignments", assignments);
    functions.push_back(f);
    result.functions.push_back({out.name, ops, temps, trig});
  }

  data coordinates{data::type::list};
  for (int k = 0; k < n; ++k) {
    data c;
    c.set("name", model.coordinates[k].name);
    c.set("index", std::to_string(k));
    coordinates.push_back(c);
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
    l.set("name", c.name);
    torque_limits.push_back(l);
  }
  data parameters{data::type::list};
  for (const auto& name : free) {
    data p;
    p.set("name", name);
    p.set("value", number(model.parameter_set.values.at(name)));
    parameters.push_back(p);
  }

  data ctx;
  ctx.set("file_name", result.file_name);
  ctx.set("generator", kGeneratorVersion);
  ctx.set("command", options.command);
  ctx.set("model_file", base_name(model.file));
  ctx.set("model_hash", model.file_hash);
  ctx.set("variant", model.variant);
  ctx.set("rules", d.rules.name);
  ctx.set("params", model.parameter_set.name);
  ctx.set("namespace", ns);
  ctx.set("size", std::to_string(n));
  ctx.set("coordinates", coordinates);
  ctx.set("functions", functions);
  ctx.set("parameters", parameters);
  ctx.set("set_values", set_values);
  ctx.set("torque_limits", torque_limits);
  if (options.runtime_parameters) ctx.set("runtime", true);
  else ctx.set("runtime", false);

  // A template can come from the user (--templates): a broken one is bad input, named by its path.
  const std::string template_path = options.template_dir + "/dynamics.hpp.mustache";
  mustache tmpl(read_template(options.template_dir));
  if (!tmpl.is_valid()) throw InputError(template_path + ": template error: " + tmpl.error_message());
  result.text = tmpl.render(ctx);
  if (!tmpl.is_valid()) throw InputError(template_path + ": template error: " + tmpl.error_message());
  return result;
}

void write_atomically(const std::string& path, const std::string& text) {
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
