// Loading and validating a model file (format: docs/MODEL_FORMAT.md).
#include "model.hpp"

#include <openssl/evp.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Dense>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <functional>
#include <limits>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

namespace ttgen {
namespace {

using GiNaC::numeric;
using GiNaC::realsymbol;

// Every error names the file and the key path.
struct Context {
  std::string file;
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw InputError(file + ": " + key + ": " + what);
  }
};

// "a, b, c"
template <typename Names>
std::string joined(const Names& names) {
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  return list;
}

void check_keys(const Context& ctx, const YAML::Node& node, const std::string& key,
                const std::set<std::string>& allowed) {
  if (!node.IsMap()) ctx.fail(key, "expected a mapping");
  for (const auto& kv : node) {
    const std::string k = kv.first.Scalar();  // check_tree made every key a scalar
    if (!allowed.count(k)) ctx.fail(key + "." + k, "unknown key (expected one of: " + joined(allowed) + ")");
  }
}

YAML::Node require(const Context& ctx, const YAML::Node& node, const std::string& key,
                   const std::string& child) {
  if (!node[child]) ctx.fail(key + "." + child, "missing key");
  return node[child];
}

// yaml-cpp converts a value only when asked and throws its own exception on a wrong type (which
// would escape as an abort). Every value is read through these, so a wrong type is an InputError
// naming the key.
std::string kind_of(const YAML::Node& n) {
  if (!n || n.IsNull()) return "nothing";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a mapping";
  return "'" + n.Scalar() + "'";
}

std::string str(const Context& ctx, const YAML::Node& n, const std::string& key) {
  if (!n || !n.IsScalar()) ctx.fail(key, "expected a single name or number, got " + kind_of(n));
  return n.Scalar();
}

bool flag(const Context& ctx, const YAML::Node& n, const std::string& key) {
  bool b = false;
  if (!n.IsScalar() || !YAML::convert<bool>::decode(n, b))
    ctx.fail(key, "expected true or false, got " + kind_of(n));
  return b;
}

// A finite number (NaN or inf would reach the exact-rational conversion and the emitted code).
double number(const Context& ctx, const YAML::Node& n, const std::string& key, const std::string& what) {
  const std::string s = str(ctx, n, key);
  try {
    size_t used = 0;
    const double v = std::stod(s, &used);
    if (used == s.size() && std::isfinite(v)) return v;
  } catch (const std::exception&) {
  }
  ctx.fail(key, "expected " + what + ", got '" + s + "'");
}

// A list of names; absent or empty means none. A single name is refused rather than ignored
// (yaml-cpp iterates a scalar as an empty list: `remove: arc2` would silently remove nothing).
std::vector<std::string> name_list(const Context& ctx, const YAML::Node& n, const std::string& key) {
  std::vector<std::string> out;
  if (!n || n.IsNull()) return out;
  if (!n.IsSequence()) ctx.fail(key, "expected a list of names, got " + kind_of(n));
  for (size_t i = 0; i < n.size(); ++i) out.push_back(str(ctx, n[i], key + "[" + std::to_string(i) + "]"));
  return out;
}

// yaml-cpp keeps duplicate keys and a lookup then silently picks one of them; it also accepts a
// list or a mapping as a key. Walks the whole document once and refuses both. The node budget
// bounds the walk over aliases (a "billion laughs" document shares nodes exponentially).
void check_tree(const Context& ctx, const YAML::Node& n, const std::string& key, long& budget) {
  if (--budget < 0) ctx.fail(key, "the document is too large (more than 100000 nodes, counting aliases)");
  const auto child = [&](const std::string& k) { return key.empty() ? k : key + "." + k; };
  const std::string here = key.empty() ? "(top level)" : key;
  if (n.IsSequence()) {
    for (size_t i = 0; i < n.size(); ++i) check_tree(ctx, n[i], key + "[" + std::to_string(i) + "]", budget);
  } else if (n.IsMap()) {
    std::set<std::string> seen;
    for (const auto& kv : n) {
      if (!kv.first.IsScalar()) ctx.fail(here, "expected a name as key, got " + kind_of(kv.first));
      const std::string k = kv.first.Scalar();
      if (!seen.insert(k).second) ctx.fail(child(k), "duplicate key");
      check_tree(ctx, kv.second, child(k), budget);
    }
  }
}

// A name that becomes a C++ identifier; the message says why one is refused.
void require_identifier(const Context& ctx, const std::string& key, const std::string& name,
                        const std::string& as_what) {
  const std::string problem = identifier_problem(name);
  if (!problem.empty()) ctx.fail(key, "expected a C++ identifier" + as_what + ", got '" + name + "': " + problem);
}

// C++ keywords (and std), and the names the generated code itself declares.
const std::set<std::string> kCppKeywords = {
    "alignas", "alignof", "and", "asm", "auto", "bool", "break", "case", "catch", "char", "class",
    "const", "constexpr", "const_cast", "continue", "decltype", "default", "delete", "do", "double",
    "dynamic_cast", "else", "enum", "explicit", "export", "extern", "false", "float", "for",
    "friend", "goto", "if", "inline", "int", "long", "mutable", "namespace", "new", "noexcept",
    "not", "nullptr", "operator", "or", "private", "protected", "public", "register",
    "reinterpret_cast", "return", "short", "signed", "sizeof", "static", "static_assert",
    "static_cast", "struct", "switch", "template", "this", "throw", "true", "try", "typedef",
    "typeid", "typename", "union", "unsigned", "using", "virtual", "void", "volatile", "while",
    "xor", "std", "main"};
const std::set<std::string> kGeneratedNames = {"T", "q", "qd", "p", "out", "M", "C", "Cqd", "f", "d", "g", "Params",
                                                "ParameterSet", "Parameters", "Equations", "Coordinate", "kSize",
                                                "kNoLimit", "kTorqueLimit", "kRuntimeParams", "qdd", "tau", "bias",
                                                "ttgen_real", "restrict", "sin_cos", "sin_cos_polynomial", "kFastMath",
                                                "angles", "sin_angles", "cos_angles"};

// Names the emitted code itself uses for locals: temporaries t<k>, sin/cos s_<q>/c_<q>, speeds
// <q>_dot, accelerations <q>_ddot, and in the fused functions the entries m_<i>_<j>, a_<i>_<j>, l_<i>_<j> of M and its
// factor, h_<i>, z_<i>, inv_d_<i>, and the outlined subtrees' helpers and arrays subtree<g>_*.
// A model name of that shape could collide, so it is refused.
bool collides_with_generated(const std::string& name) {
  static const std::regex generated(
      R"((t[0-9]+)|([sc]_.*)|(.*_d?dot)|(__.*)|(_[A-Z].*)|([malhz]_[0-9]+(_[0-9]+)?)|(inv_d_[0-9]+)|(subtree[0-9]+_.*))");
  return std::regex_match(name, generated);
}

std::string show(const ex& e) {
  std::ostringstream os;
  os << e;
  return os.str();
}

// " (did you mean 'm_P'?)" for the known name closest to `name` by edit distance, if close; of
// equally close names, the one sharing the longest prefix.
template <typename Names>
std::string closest_name_hint(const std::string& name, const Names& known) {
  std::string best;
  size_t best_distance = std::string::npos, best_prefix = 0;
  for (const auto& entry : known) {
    const std::string& candidate = entry.first;
    std::vector<size_t> row(candidate.size() + 1);
    for (size_t j = 0; j <= candidate.size(); ++j) row[j] = j;
    for (size_t i = 1; i <= name.size(); ++i) {
      size_t diagonal = row[0];
      row[0] = i;
      for (size_t j = 1; j <= candidate.size(); ++j) {
        const size_t up = row[j];
        row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (name[i - 1] == candidate[j - 1] ? 0 : 1)});
        diagonal = up;
      }
    }
    size_t prefix = 0;
    while (prefix < name.size() && prefix < candidate.size() && name[prefix] == candidate[prefix]) ++prefix;
    if (row.back() < best_distance || (row.back() == best_distance && prefix > best_prefix))
      best_distance = row.back(), best_prefix = prefix, best = candidate;
  }
  return best_distance <= std::max<size_t>(2, name.size() / 3) ? " (did you mean '" + best + "'?)" : "";
}

class Parser {
 public:
  Parser(const Context& ctx, const std::map<std::string, realsymbol>& params) : ctx_(ctx) {
    for (const auto& [name, sym] : params) table_[name] = sym;
  }
  // Parses a numeric or symbolic expression over the declared parameters.
  ex expr(const YAML::Node& n, const std::string& key) const {
    if (!n || !n.IsScalar()) ctx_.fail(key, "expected a number or an expression in the parameters");
    const std::string text = n.Scalar();
    if (const std::string why = unbounded_number(text); !why.empty())
      ctx_.fail(key, "cannot read '" + text + "': " + why);
    ex e;
    try {
      GiNaC::parser reader(table_, /*strict=*/true, functions());
      // The parser reads "0.5" as an inexact float: make every number an exact rational so no
      // inexact exponent or coefficient enters the derivation (GiNaC's C printer trap).
      e = rationalize(reader(text));
    } catch (const std::exception& err) {
      // GiNaC names an unknown symbol as 'find_or_insert_symbol: symbol "m_P" not found'.
      const std::string what = err.what();
      const std::string marker = "symbol \"";
      const size_t at = what.find(marker), end = at == std::string::npos ? at : what.find('"', at + marker.size());
      if (end != std::string::npos) {
        const std::string name = what.substr(at + marker.size(), end - at - marker.size());
        ctx_.fail(key, "'" + name + "' in '" + text + "' is not a parameter: no parameter set gives it a value" +
                           closest_name_hint(name, table_));
      }
      ctx_.fail(key, "cannot read '" + text + "' as an expression in the declared parameters (" + what + ")");
    }
    for (auto it = e.preorder_begin(); it != e.preorder_end(); ++it)
      if (GiNaC::is_a<GiNaC::symbol>(*it)) used_.insert(GiNaC::ex_to<GiNaC::symbol>(*it).get_name());
    return e;
  }
  // The parameters the expressions read so far.
  const std::set<std::string>& used() const { return used_; }
  // The functions an expression may call. GiNaC's full table has factorial, pow, zeta and
  // others whose exact value can take forever (factorial(10^9)); a model needs none of them.
  static const GiNaC::prototype_table& functions() {
    static const GiNaC::prototype_table table = [] {
      static const std::set<std::string> allowed = {"sqrt", "sin", "cos", "tan", "asin", "acos", "atan"};
      GiNaC::prototype_table t;
      for (const auto& [proto, read] : GiNaC::get_default_reader())
        if (allowed.count(proto.first)) t[proto] = read;
      return t;
    }();
    return table;
  }
  // GiNaC evaluates a number raised to a number exactly while parsing, so 2^(10^10) never
  // returns. Every exponent must be a short literal (l_P^2, x^(-1/2)) and a power is not raised
  // again; then every number of the text is bounded by its length. Empty if the text is fine.
  static std::string unbounded_number(const std::string& text) {
    static const std::regex exponent(R"(^\s*(\(\s*[-+]?\d{1,2}(\s*/\s*\d{1,2})?\s*\)|[-+]?\d{1,2}(?![\d.eE])))");
    const char* rule = "an exponent must be an integer or a fraction of at most two digits (l_P^2, x^(1/2)), "
                       "and a power cannot be raised again";
    for (size_t i = text.find('^'); i != std::string::npos; i = text.find('^', i + 1)) {
      std::smatch m;
      const std::string after = text.substr(i + 1);
      if (!std::regex_search(after, m, exponent)) return rule;
      if (after.find_first_not_of(" \t", m.length()) < after.size() && after[after.find_first_not_of(" \t", m.length())] == '^')
        return rule;
      // The base: a parenthesized group must not hold a power itself ((2^99)^99).
      size_t j = text.find_last_not_of(" \t", i == 0 ? std::string::npos : i - 1);
      if (j != std::string::npos && text[j] == ')') {
        int depth = 0;
        for (size_t k = j + 1; k-- > 0;) {
          if (text[k] == ')') ++depth;
          else if (text[k] == '(' && --depth == 0) break;
          else if (text[k] == '^') return rule;
        }
      }
    }
    return "";
  }
  Vec3 vec3(const YAML::Node& n, const std::string& key) const {
    if (!n || !n.IsSequence() || n.size() != 3) ctx_.fail(key, "expected a list of 3 entries");
    Vec3 v;
    for (int i = 0; i < 3; ++i) v[i] = expr(n[i], key + "[" + std::to_string(i) + "]");
    return v;
  }
  Mat3 mat3(const YAML::Node& n, const std::string& key) const {
    if (!n || !n.IsSequence() || n.size() != 3) ctx_.fail(key, "expected a 3x3 list of lists");
    Mat3 m;
    for (int i = 0; i < 3; ++i) m[i] = vec3(n[i], key + "[" + std::to_string(i) + "]");
    return m;
  }
  static ex rationalize(const ex& e) {
    if (GiNaC::is_a<numeric>(e)) {
      const numeric& x = GiNaC::ex_to<numeric>(e);
      // A complex number stays as it is (to_double would drop its imaginary part): refused later.
      if (x.is_rational() || !x.is_real()) return e;
      if (!std::isfinite(x.to_double()))
        throw std::domain_error("the number " + show(e) + " is beyond the range of float");
      return decimal_to_rational(x.to_double());
    }
    return e.map([](const ex& s) { return rationalize(s); });
  }
  // The shortest decimal that round-trips v, as an exact rational (0.1 -> 1/10).
  static ex decimal_to_rational(double v) {
    // "inf"/"nan" have no exponent to read; callers validate first, this keeps it a clean error.
    if (!std::isfinite(v)) throw std::domain_error("exact_decimal: not a finite number");
    char buf[64];
    const auto res = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::scientific);
    const std::string s(buf, res.ptr);  // [-]d[.ddd]e[+-]XX
    const auto e = s.find('e');
    std::string mant = s.substr(0, e);
    const int exp10 = std::stoi(s.substr(e + 1));
    const bool neg = mant[0] == '-';
    if (neg) mant = mant.substr(1);
    int frac = 0;
    if (const auto dot = mant.find('.'); dot != std::string::npos) {
      frac = static_cast<int>(mant.size() - dot - 1);
      mant.erase(dot, 1);
    }
    const numeric r = numeric(mant.c_str()) * GiNaC::pow(numeric(10), numeric(exp10 - frac));
    return neg ? -r : r;
  }

 private:
  const Context& ctx_;
  GiNaC::symtab table_;
  mutable std::set<std::string> used_;
};

Mat3 rotation_z_degrees(double deg) {
  // Exact for multiples of 90 degrees (the arm mounts), which keeps the symbolic forms clean.
  const long k = std::lround(deg / 90.0);
  Mat3 R;
  if (std::abs(deg - 90.0 * k) < 1e-12) {
    const int kk = static_cast<int>(((k % 4) + 4) % 4);
    const int cs[4] = {1, 0, -1, 0}, sn[4] = {0, 1, 0, -1};
    const ex c = cs[kk], s = sn[kk];
    R = {Vec3{c, -s, 0}, Vec3{s, c, 0}, Vec3{0, 0, 1}};
  } else {
    const ex a = GiNaC::Pi * Parser::decimal_to_rational(deg) / 180;
    R = {Vec3{cos(a), -sin(a), 0}, Vec3{sin(a), cos(a), 0}, Vec3{0, 0, 1}};
  }
  return R;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (size_t pos = 0; (pos = s.find(from, pos)) != std::string::npos; pos += to.size())
    s.replace(pos, from.size(), to);
  return s;
}

// Copies a YAML tree with "{key}" placeholders in scalars replaced (template instancing).
YAML::Node instantiate(const YAML::Node& n, const std::map<std::string, std::string>& vars) {
  if (n.IsScalar()) {
    std::string s = n.Scalar();
    for (const auto& [k, v] : vars) s = replace_all(s, "{" + k + "}", v);
    return YAML::Node(s);
  }
  if (n.IsSequence()) {
    YAML::Node out(YAML::NodeType::Sequence);
    for (const auto& c : n) out.push_back(instantiate(c, vars));
    return out;
  }
  if (n.IsMap()) {
    YAML::Node out(YAML::NodeType::Map);
    for (const auto& kv : n) out[kv.first.Scalar()] = instantiate(kv.second, vars);  // keys checked scalar
    return out;
  }
  return n;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the model file");
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

void check_inertia(const Context& ctx, const std::string& key, const Mat3& I,
                   const GiNaC::exmap& values) {
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const ex v = I[i][j].subs(values).evalf();
      if (!GiNaC::is_a<numeric>(v)) ctx.fail(key, "could not evaluate the inertia tensor");
      m(i, j) = GiNaC::ex_to<numeric>(v).to_double();
    }
  if ((m - m.transpose()).cwiseAbs().maxCoeff() > 1e-15 * m.cwiseAbs().maxCoeff())
    ctx.fail(key, "expected a symmetric inertia tensor");
  const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(m).eigenvalues();
  if (ev.minCoeff() <= 0)
    ctx.fail(key, "expected a positive definite inertia tensor (principal moments " +
                      std::to_string(ev[0]) + ", " + std::to_string(ev[1]) + ", " +
                      std::to_string(ev[2]) + ")");
  // A real mass distribution has each principal moment at most the sum of the other two.
  const double slack = 1e-12 * ev.sum();
  if (ev[2] > ev[0] + ev[1] + slack)
    ctx.fail(key, "principal moments break the triangle inequality (" + std::to_string(ev[2]) +
                      " > " + std::to_string(ev[0]) + " + " + std::to_string(ev[1]) + ")");
}

// The parameter sets an expression is evaluated in: the chosen one first (so its name is the one
// reported when several fail), then the others.
using SetValues = std::vector<std::pair<std::string, GiNaC::exmap>>;

// An expression of the model as the emitted code will meet it: every number in it real and within
// float's range (10^400 would print as T(inf); sqrt(-1) is I), and its value in every parameter
// set a finite real number (1/d with d a structural zero of a set divides by zero there).
// Returns the values, in the order of `sets`.
std::vector<double> check_expression(const Context& ctx, const std::string& key, const ex& e, const SetValues& sets) {
  const double big = std::numeric_limits<float>::max();
  std::function<void(const ex&)> numbers = [&](const ex& x) {
    if (GiNaC::is_a<numeric>(x)) {
      const numeric& v = GiNaC::ex_to<numeric>(x);
      if (!v.is_real()) ctx.fail(key, "expected a real expression, got the complex number " + show(x));
      if (GiNaC::abs(v) > numeric(big))
        ctx.fail(key, "the number " + show(GiNaC::numeric(v).evalf()) + " is beyond the range of float (the generated code's smallest scalar)");
      return;
    }
    for (size_t i = 0; i < x.nops(); ++i) numbers(x.op(i));
  };
  numbers(e);
  std::vector<double> values;
  for (const auto& [set, subs] : sets) {
    ex v;
    try {
      v = e.subs(subs).evalf();
    } catch (const std::exception& err) {  // GiNaC::pole_error, CLN overflow
      ctx.fail(key, "cannot evaluate '" + show(e) + "' in parameter set '" + set + "' (" + err.what() +
                        "; a parameter that is 0 in a set is a structural zero there and cannot divide)");
    }
    if (!GiNaC::is_a<numeric>(v) || !GiNaC::ex_to<numeric>(v).is_real())
      ctx.fail(key, "expected a real number in parameter set '" + set + "', got " + show(v));
    const double d = GiNaC::ex_to<numeric>(v).to_double();
    if (!std::isfinite(d) || std::abs(d) > big)
      ctx.fail(key, "the value " + show(v) + " in parameter set '" + set + "' is beyond the range of float");
    values.push_back(d);
  }
  return values;
}

// The text in, its document out: YAML parsed, every key a unique scalar, the top-level and
// `defaults` keys known.
YAML::Node read_document(const Context& ctx, const std::string& text) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(ctx.file + ": malformed YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (!root.IsMap()) ctx.fail("(top level)", "expected a mapping");
  long budget = 100000;
  check_tree(ctx, root, "", budget);
  check_keys(ctx, root, "(top level)",
             {"name", "gravity", "base_body", "bodies", "templates", "instances", "variants",
              "parameter_sets", "defaults"});
  if (const YAML::Node defaults = root["defaults"]) check_keys(ctx, defaults, "defaults", {"variant", "params"});
  return root;
}

// The document in, the model's name out.
std::string model_name(const Context& ctx, const YAML::Node& root) {
  const std::string name = str(ctx, require(ctx, root, "", "name"), "name");
  require_identifier(ctx, "name", name, "");
  return name;
}

// The names declared and the one requested (empty: the file's `defaults`, else the first declared)
// in, the chosen name out. `option` is both the command-line flag and the `defaults` key.
std::string chosen_name(const Context& ctx, const YAML::Node& root, const std::string& option, const std::string& what,
                        const std::vector<std::string>& declared, const std::string& requested) {
  const auto is_declared = [&](const std::string& n) {
    return std::find(declared.begin(), declared.end(), n) != declared.end();
  };
  std::string name = requested;
  const YAML::Node defaults = root["defaults"];
  if (name.empty() && defaults && defaults[option]) {
    const std::string key = "defaults." + option;
    if (!defaults[option].IsScalar()) ctx.fail(key, "expected a name");
    name = defaults[option].Scalar();
    if (!is_declared(name)) ctx.fail(key, "'" + name + "' is not declared in the file");
  } else if (name.empty()) {
    name = declared.front();
  }
  if (!is_declared(name))
    throw InputError(ctx.file + ": " + what + " '" + name + "' is not defined (--" + option +
                     " expects one of: " + joined(declared) + ")");
  return name;
}

// The document in, every set's values out, each with what it inherits (a set overrides those).
std::map<std::string, std::map<std::string, double>> read_parameter_sets(const Context& ctx,
                                                                           const YAML::Node& root) {
  const YAML::Node sets = require(ctx, root, "", "parameter_sets");
  if (!sets.IsMap() || sets.size() == 0) ctx.fail("parameter_sets", "expected a mapping of named sets");
  std::map<std::string, std::map<std::string, double>> raw;
  std::map<std::string, std::string> inherit;
  for (const auto& kv : sets) {
    const std::string set = kv.first.Scalar();
    if (!kv.second.IsMap()) ctx.fail("parameter_sets." + set, "expected a mapping name: value");
    for (const auto& p : kv.second) {
      const std::string name = p.first.Scalar();
      const std::string key = "parameter_sets." + set + "." + name;
      if (name == "inherit") {
        inherit[set] = str(ctx, p.second, key);
        continue;
      }
      require_identifier(ctx, key, name, " as parameter name");
      const double v = number(ctx, p.second, key, "a finite number");
      // The emitted code compiles for float too: a value beyond its range would be inf there.
      if (std::abs(v) > std::numeric_limits<float>::max())
        ctx.fail(key, "expected a number within the range of float (the generated code's smallest scalar), got '" +
                          p.second.Scalar() + "'");
      raw[set][name] = v;
    }
  }
  // Resolve inheritance (a set overrides what it inherits).
  std::map<std::string, std::map<std::string, double>> resolved;
  std::function<std::map<std::string, double>(const std::string&, int)> resolve =
      [&](const std::string& set, int depth) {
        if (depth > 8) ctx.fail("parameter_sets." + set + ".inherit", "inheritance cycle");
        std::map<std::string, double> values;
        if (inherit.count(set)) {
          if (!raw.count(inherit[set]) && !inherit.count(inherit[set]))
            ctx.fail("parameter_sets." + set + ".inherit", "unknown set '" + inherit[set] + "'");
          values = resolve(inherit[set], depth + 1);
        }
        for (const auto& [k, v] : raw[set]) values[k] = v;
        return values;
      };
  for (const auto& kv : sets) resolved[kv.first.Scalar()] = resolve(kv.first.Scalar(), 0);
  return resolved;
}

// The parameters as declared: every name a set gives a value to, every set's values, the chosen set.
struct Parameters {
  std::map<std::string, realsymbol> symbols;
  std::vector<std::string> order;      // first appearance in the file (deterministic output)
  std::vector<std::string> set_names;  // declaration order; the first is the default
  ParameterSet chosen;
  SetValues set_values;                // every set's values as a substitution, the chosen set first
};

// The document and the requested set in, the parameters out, every set giving each a value.
Parameters read_parameters(const Context& ctx, const YAML::Node& root, const std::string& requested_set) {
  const auto sets = read_parameter_sets(ctx, root);
  Parameters parameters;
  for (const auto& kv : root["parameter_sets"]) {
    const std::string set = kv.first.Scalar();
    require_identifier(ctx, "parameter_sets." + set, set, " as set name");
    parameters.set_names.push_back(set);
  }
  const std::string chosen = chosen_name(ctx, root, "params", "parameter set", parameters.set_names, requested_set);
  for (const auto& kv : root["parameter_sets"])
    for (const auto& p : kv.second) {
      const std::string name = p.first.Scalar();
      if (name != "inherit" && !parameters.symbols.count(name)) {
        parameters.symbols.emplace(name, realsymbol(name));
        parameters.order.push_back(name);
      }
    }
  for (const std::string& set : parameters.set_names)
    for (const std::string& name : parameters.order)
      if (!sets.at(set).count(name)) ctx.fail("parameter_sets." + set + "." + name, "missing value");
  parameters.chosen = ParameterSet{chosen, sets.at(chosen)};
  for (const std::string& set : parameters.set_names) {
    GiNaC::exmap values;
    for (const auto& [name, v] : sets.at(set)) values[parameters.symbols.at(name)] = exact_decimal(v);
    if (set == chosen) parameters.set_values.insert(parameters.set_values.begin(), {set, values});
    else parameters.set_values.emplace_back(set, values);
  }
  return parameters;
}

// The file's expressions, read over the declared parameters and each checked in every parameter
// set (check_expression); it remembers the parameters they read.
class Expressions {
 public:
  Expressions(const Context& ctx, const Parameters& parameters)
      : ctx_(ctx), parse_(ctx, parameters.symbols), set_values_(parameters.set_values) {}
  ex expr(const YAML::Node& n, const std::string& key) const {
    const ex e = parse_.expr(n, key);
    check(key, e);
    return e;
  }
  Vec3 vec3(const YAML::Node& n, const std::string& key) const {
    if (!n || !n.IsSequence() || n.size() != 3) ctx_.fail(key, "expected a list of 3 entries");
    Vec3 v;
    for (int i = 0; i < 3; ++i) v[i] = expr(n[i], key + "[" + std::to_string(i) + "]");
    return v;
  }
  // An inertia tensor: its entries are read one by one, and checked as the tensor's key.
  Mat3 inertia(const YAML::Node& n, const std::string& key) const {
    const Mat3 I = parse_.mat3(n, key);
    for (const auto& row : I)
      for (const ex& e : row) check(key, e);
    return I;
  }
  // The values of an expression read, in the order of set_values().
  std::vector<double> check(const std::string& key, const ex& e) const {
    return check_expression(ctx_, key, e, set_values_);
  }
  const SetValues& set_values() const { return set_values_; }
  const std::set<std::string>& used() const { return parse_.used(); }

 private:
  const Context& ctx_;
  const Parser parse_;
  const SetValues& set_values_;
};

// One body of the file as read, before a variant keeps or removes it.
struct BodyEntry {
  Body body;
  std::string parent;  // a body's name, or world
  std::optional<Coordinate> coordinate;  // a revolute or prismatic joint's coordinate
};
using BodyNode = std::pair<YAML::Node, std::string>;  // a body's node, its key path for messages

// Every body of the file as read, whatever a variant keeps.
struct Bodies {
  std::vector<BodyEntry> entries;          // file order, parents before children
  std::map<std::string, int> index;        // body name -> entry
  std::set<std::string> coordinate_names;  // every joint's
  std::string base;                        // `base_body`, empty if none
};

struct VariantSpec {
  std::set<std::string> fixed;  // coordinates locked at 0
  std::vector<bool> removed;    // per body entry: removed (itself or an ancestor named in `remove`)
};
struct Variants {
  std::vector<std::string> names;  // declaration order; the first is the default
  std::map<std::string, VariantSpec> specs;
};

// The document in, the bodies' nodes out: the plain list, then template instances appended in
// order, each with its key path for messages.
std::vector<BodyNode> body_nodes_of(const Context& ctx, const YAML::Node& root) {
  std::vector<BodyNode> body_nodes;
  const YAML::Node bodies = require(ctx, root, "", "bodies");
  if (!bodies.IsSequence()) ctx.fail("bodies", "expected a list");
  for (size_t i = 0; i < bodies.size(); ++i) body_nodes.emplace_back(bodies[i], "bodies[" + std::to_string(i) + "]");
  if (root["instances"]) {
    const YAML::Node templates = require(ctx, root, "", "templates");
    if (!templates.IsMap()) ctx.fail("templates", "expected a mapping of named templates");
    const YAML::Node instances = root["instances"];
    if (!instances.IsSequence()) ctx.fail("instances", "expected a list");
    for (size_t k = 0; k < instances.size(); ++k) {
      const std::string key = "instances[" + std::to_string(k) + "]";
      const YAML::Node inst = instances[k];
      check_keys(ctx, inst, key, {"template", "i", "parent", "mount_yaw_deg", "spin"});
      const std::string tname = str(ctx, require(ctx, inst, key, "template"), key + ".template");
      if (!templates[tname]) ctx.fail(key + ".template", "unknown template '" + tname + "'");
      const std::map<std::string, std::string> vars = {
          {"i", str(ctx, require(ctx, inst, key, "i"), key + ".i")},
          {"parent", str(ctx, require(ctx, inst, key, "parent"), key + ".parent")}};
      const YAML::Node chain = templates[tname];
      if (!chain.IsSequence()) ctx.fail("templates." + tname, "expected a list of bodies");
      for (size_t b = 0; b < chain.size(); ++b) {
        YAML::Node node = instantiate(chain[b], vars);
        if (!node.IsMap()) ctx.fail("templates." + tname + "[" + std::to_string(b) + "]", "expected a mapping");
        if (b == 0 && inst["mount_yaw_deg"]) node["mount_yaw_deg"] = inst["mount_yaw_deg"];
        if (inst["spin"]) node["spin"] = inst["spin"];
        body_nodes.emplace_back(node, key + " (templates." + tname + "[" + std::to_string(b) + "])");
      }
    }
  }
  return body_nodes;
}

// A joint's `type` in, its JointType out.
JointType joint_type(const Context& ctx, const YAML::Node& joint, const std::string& jkey) {
  const std::string type = str(ctx, require(ctx, joint, jkey, "type"), jkey + ".type");
  if (type == "revolute") return JointType::Revolute;
  if (type == "prismatic") return JointType::Prismatic;
  if (type == "fixed") return JointType::Fixed;
  ctx.fail(jkey + ".type", "expected revolute, prismatic or fixed, got '" + type + "'");
}

// A joint's `axis` in, its unit vector out.
std::array<double, 3> joint_axis(const Context& ctx, const YAML::Node& joint, const std::string& jkey) {
  const YAML::Node axis = require(ctx, joint, jkey, "axis");
  if (!axis.IsSequence() || axis.size() != 3) ctx.fail(jkey + ".axis", "expected a list of 3 numbers");
  std::array<double, 3> a{};
  double norm = 0;
  for (int i = 0; i < 3; ++i) {
    a[i] = number(ctx, axis[i], jkey + ".axis[" + std::to_string(i) + "]", "a finite number");
    norm += a[i] * a[i];
  }
  // Axes along a frame axis keep the rotation exact; others must be unit vectors.
  if (std::abs(norm - 1.0) > 1e-12) ctx.fail(jkey + ".axis", "expected a unit vector");
  return a;
}

// A body's node with a revolute or prismatic joint in, the joint's coordinate out: a name no earlier
// coordinate nor any parameter has, its flags, torque limit, spin and range.
Coordinate read_coordinate(const Context& ctx, const YAML::Node& node, const std::string& key, JointType type,
                           const Bodies& earlier, const Parameters& parameters) {
  const YAML::Node joint = node["joint"];
  const std::string jkey = key + ".joint";
  const std::string cname = str(ctx, require(ctx, joint, jkey, "coordinate"), jkey + ".coordinate");
  require_identifier(ctx, jkey + ".coordinate", cname, "");
  if (collides_with_generated(cname))
    ctx.fail(jkey + ".coordinate", "expected a C++ identifier not of the forms t<k>, s_*, c_*, *_dot, *_ddot, subtree<k>_*, got '" + cname + "'");
  if (earlier.coordinate_names.count(cname) || parameters.symbols.count(cname))
    ctx.fail(jkey + ".coordinate", "duplicate name '" + cname + "'");
  Coordinate c;
  c.name = cname;
  c.type = type;
  c.q = realsymbol(cname), c.qd = realsymbol(cname + "_dot"), c.qdd = realsymbol(cname + "_ddot");
  c.s = realsymbol("s_" + cname), c.c = realsymbol("c_" + cname);
  c.actuated = joint["actuated"] && flag(ctx, joint["actuated"], jkey + ".actuated");
  c.fast = joint["fast"] && flag(ctx, joint["fast"], jkey + ".fast");
  if (joint["torque_limit"]) {
    c.torque_limit = str(ctx, joint["torque_limit"], jkey + ".torque_limit");
    if (!parameters.symbols.count(c.torque_limit))
      ctx.fail(jkey + ".torque_limit", "unknown parameter '" + c.torque_limit + "'" +
                                           closest_name_hint(c.torque_limit, parameters.symbols));
  }
  if (node["spin"]) {
    const std::string spin = str(ctx, node["spin"], key + ".spin");
    if (spin != "1" && spin != "+1" && spin != "-1") ctx.fail(key + ".spin", "expected +1 or -1, got '" + spin + "'");
    c.spin = spin == "-1" ? -1 : 1;
  }
  c.range = type == JointType::Revolute ? std::array<double, 2>{-M_PI, M_PI} : std::array<double, 2>{-1.0, 1.0};
  if (joint["range"]) {
    const YAML::Node r = joint["range"];
    const std::string rkey = jkey + ".range";
    if (!r.IsSequence() || r.size() != 2) ctx.fail(rkey, "expected [low, high]");
    c.range = {number(ctx, r[0], rkey + "[0]", "a finite number"), number(ctx, r[1], rkey + "[1]", "a finite number")};
    if (!(c.range[0] < c.range[1])) ctx.fail(rkey, "expected [low, high] with low < high");
  }
  return c;
}

// A body's `propeller` in, its coefficients out: on a revolute joint, non-negative in every set.
Propeller read_propeller(const Context& ctx, const YAML::Node& p, const std::string& pkey, JointType joint,
                         const Expressions& expressions) {
  check_keys(ctx, p, pkey, {"thrust", "drag"});
  if (joint != JointType::Revolute) ctx.fail(pkey, "a propeller needs a revolute joint");
  const Propeller propeller{expressions.expr(require(ctx, p, pkey, "thrust"), pkey + ".thrust"),
                            expressions.expr(require(ctx, p, pkey, "drag"), pkey + ".drag")};
  for (const ex& k : {propeller.thrust, propeller.drag})
    for (const double v : expressions.check(pkey, k))
      if (v < 0) ctx.fail(pkey, "expected non-negative thrust and drag coefficients");
  return propeller;
}

// A body's node and the bodies before it in, the body as read and checked in every set out.
BodyEntry read_body(const Context& ctx, const YAML::Node& node, const std::string& key, const Bodies& earlier,
                    const Parameters& parameters, const Expressions& expressions) {
  check_keys(ctx, node, key,
             {"name", "parent", "origin", "mount_yaw_deg", "joint", "mass", "com", "inertia", "propeller", "spin"});
  BodyEntry entry;
  Body& body = entry.body;
  body.name = str(ctx, require(ctx, node, key, "name"), key + ".name");
  require_identifier(ctx, key + ".name", body.name, "");
  if (earlier.index.count(body.name)) ctx.fail(key + ".name", "duplicate body name '" + body.name + "'");
  entry.parent = str(ctx, require(ctx, node, key, "parent"), key + ".parent");
  if (entry.parent == body.name) ctx.fail(key + ".parent", "a body cannot be its own parent");
  if (entry.parent != "world" && !earlier.index.count(entry.parent))
    ctx.fail(key + ".parent", "unknown body '" + entry.parent + "' (parents must come before children)");
  body.origin = node["origin"] ? expressions.vec3(node["origin"], key + ".origin") : Vec3{0, 0, 0};
  double yaw = 0;
  if (node["mount_yaw_deg"]) {
    yaw = number(ctx, node["mount_yaw_deg"], key + ".mount_yaw_deg", "a finite number of degrees");
    if (std::abs(yaw) > 360) ctx.fail(key + ".mount_yaw_deg", "expected a number of degrees in [-360, 360]");
  }
  body.R_parent_mount = rotation_z_degrees(yaw);

  const YAML::Node joint = require(ctx, node, key, "joint");
  const std::string jkey = key + ".joint";
  check_keys(ctx, joint, jkey, {"type", "axis", "coordinate", "actuated", "fast", "torque_limit", "range"});
  body.joint = joint_type(ctx, joint, jkey);
  if (body.joint != JointType::Fixed) {
    body.axis = joint_axis(ctx, joint, jkey);
    entry.coordinate = read_coordinate(ctx, node, key, body.joint, earlier, parameters);
  }

  if (node["mass"]) {
    body.massless = false;
    body.mass = expressions.expr(node["mass"], key + ".mass");
    body.com = expressions.vec3(require(ctx, node, key, "com"), key + ".com");
    body.inertia = expressions.inertia(require(ctx, node, key, "inertia"), key + ".inertia");
    for (const auto& [set, values] : expressions.set_values()) {
      const ex m = body.mass.subs(values).evalf();  // real and finite: checked above
      if (GiNaC::ex_to<numeric>(m).to_double() <= 0)
        ctx.fail(key + ".mass", "expected a positive mass in parameter set '" + set + "', got " + show(m));
      check_inertia(ctx, key + ".inertia", body.inertia, values);
    }
  } else if (node["com"] || node["inertia"]) {
    ctx.fail(key + ".mass", "missing key (a body with com/inertia needs a mass)");
  }
  if (node["propeller"]) body.propeller = read_propeller(ctx, node["propeller"], key + ".propeller", body.joint, expressions);
  return entry;
}

// The body nodes in, every body read and checked out (whatever a variant keeps), with the base body.
Bodies read_bodies(const Context& ctx, const YAML::Node& root, const std::vector<BodyNode>& nodes,
                   const Parameters& parameters, const Expressions& expressions) {
  Bodies bodies;
  for (const auto& [node, key] : nodes) {
    BodyEntry entry = read_body(ctx, node, key, bodies, parameters, expressions);
    if (entry.coordinate) bodies.coordinate_names.insert(entry.coordinate->name);
    bodies.index[entry.body.name] = static_cast<int>(bodies.entries.size());
    bodies.entries.push_back(std::move(entry));
  }
  bodies.base = root["base_body"] ? str(ctx, root["base_body"], "base_body") : "";
  if (!bodies.base.empty() && !bodies.index.count(bodies.base)) ctx.fail("base_body", "unknown body '" + bodies.base + "'");
  return bodies;
}

// The document and the bodies in, every variant out (fixed coordinates, removed subtrees), each
// checked against the bodies.
Variants read_variants(const Context& ctx, const YAML::Node& root, const Bodies& bodies) {
  const YAML::Node variants = require(ctx, root, "", "variants");
  if (!variants.IsMap()) ctx.fail("variants", "expected a mapping");
  if (variants.size() == 0) ctx.fail("variants", "expected at least one variant (the first is the default)");
  Variants out;
  for (const auto& kv : variants) {
    const std::string name = kv.first.Scalar();
    const std::string vkey = "variants." + name;
    // Variant and parameter-set names become part of generated file and namespace names.
    require_identifier(ctx, vkey, name, " as variant name");
    out.names.push_back(name);
    check_keys(ctx, kv.second, vkey, {"fixed", "remove"});
    std::set<std::string> fixed, remove;
    for (const auto& f : name_list(ctx, kv.second["fixed"], vkey + ".fixed")) {
      if (!bodies.coordinate_names.count(f)) ctx.fail(vkey + ".fixed", "unknown coordinate '" + f + "'");
      fixed.insert(f);
    }
    for (const auto& r : name_list(ctx, kv.second["remove"], vkey + ".remove")) {
      if (!bodies.index.count(r)) ctx.fail(vkey + ".remove", "unknown body '" + r + "'");
      remove.insert(r);
    }
    std::vector<bool> removed(bodies.entries.size(), false);
    int left = 0;
    for (size_t b = 0; b < bodies.entries.size(); ++b) {
      const BodyEntry& e = bodies.entries[b];
      removed[b] = remove.count(e.body.name) || (e.parent != "world" && removed[bodies.index.at(e.parent)]);
      if (!removed[b] && e.coordinate && !fixed.count(e.coordinate->name)) ++left;
      // The propeller rules and forces act through the spin coordinate: a locked propeller has none.
      if (e.body.propeller && e.coordinate && fixed.count(e.coordinate->name))
        ctx.fail(vkey + ".fixed", "'" + e.coordinate->name + "' is the joint of propeller '" + e.body.name +
                                      "' and cannot be fixed (remove the body instead)");
    }
    if (!bodies.base.empty() && removed[bodies.index.at(bodies.base)])
      ctx.fail(vkey + ".remove", "removes the base body '" + bodies.base + "'");
    if (left == 0) ctx.fail(vkey, "the variant leaves no coordinates");
    out.specs[name] = {fixed, removed};
  }
  return out;
}

// The bodies and the chosen variant in, its tree added to the model: kept bodies in file order,
// parents before children, a fixed coordinate's joint locked at 0.
void add_tree(const Bodies& bodies, const VariantSpec& variant, Model& model) {
  const auto& [fixed, removed] = variant;
  std::map<std::string, int> body_index;
  for (size_t b = 0; b < bodies.entries.size(); ++b) {
    if (removed[b]) continue;
    const BodyEntry& entry = bodies.entries[b];
    Body body = entry.body;
    body.parent = entry.parent == "world" ? -1 : body_index.at(entry.parent);
    if (const auto& c = entry.coordinate) {
      if (fixed.count(c->name)) {
        body.joint = JointType::Fixed;  // locked at 0
      } else {
        body.coordinate = static_cast<int>(model.coordinates.size());
        model.coordinates.push_back(*c);
      }
    }
    body_index[body.name] = static_cast<int>(model.bodies.size());
    model.bodies.push_back(body);
  }
  if (!bodies.base.empty()) model.base_body = body_index.at(bodies.base);
}

// The expressions and the bodies in, the parameters the file reads out: in its expressions, and
// as joints' torque limits (whether or not the variant keeps the joint).
std::set<std::string> used_parameters(const Expressions& expressions, const Bodies& bodies) {
  std::set<std::string> used = expressions.used();
  for (const BodyEntry& e : bodies.entries)
    if (e.coordinate && !e.coordinate->torque_limit.empty()) used.insert(e.coordinate->torque_limit);
  return used;
}

// The document and the parameters read in, nothing out: a value no expression reads is a mistake
// (a misspelled name, a leftover), named with the closest name an expression does read.
void require_every_parameter_used(const Context& ctx, const YAML::Node& root, const std::set<std::string>& used) {
  for (const auto& kv : root["parameter_sets"])
    for (const auto& p : kv.second) {
      const std::string name = p.first.Scalar();
      if (name == "inherit" || used.count(name)) continue;
      std::map<std::string, int> candidates;
      for (const std::string& u : used) candidates[u] = 0;
      ctx.fail("parameter_sets." + kv.first.Scalar() + "." + name,
               "parameter '" + name + "' is given a value but no expression of the model uses it" +
                   closest_name_hint(name, candidates));
    }
}

// The assembled model in, folded: the chosen set's structural zeros substituted once, here, so every
// later stage sees the ideal geometry's products of inertia and offsets as plain zeros.
void fold_structural_zeros(Model& model) {
  const GiNaC::exmap zeros = model.structural_zeros();
  for (Body& body : model.bodies) {
    body.mass = body.mass.subs(zeros);
    for (int i = 0; i < 3; ++i) {
      body.origin[i] = body.origin[i].subs(zeros);
      body.com[i] = body.com[i].subs(zeros);
      for (int j = 0; j < 3; ++j) {
        body.inertia[i][j] = body.inertia[i][j].subs(zeros);
        body.R_parent_mount[i][j] = body.R_parent_mount[i][j].subs(zeros);
      }
    }
    if (body.propeller) {
      body.propeller->thrust = body.propeller->thrust.subs(zeros);
      body.propeller->drag = body.propeller->drag.subs(zeros);
    }
  }
  model.gravity = model.gravity.subs(zeros);
}

}  // namespace

ex exact_decimal(double v) { return Parser::decimal_to_rational(v); }

std::string identifier_problem(const std::string& name) {
  static const std::regex id("[A-Za-z_][A-Za-z0-9_]*");
  if (!std::regex_match(name, id)) return "not of the form [A-Za-z_][A-Za-z0-9_]*";
  if (name.size() > 64) return "longer than 64 characters";
  if (kCppKeywords.count(name)) return "a C++ keyword or a name of the standard library";
  if (kGeneratedNames.count(name)) return "reserved by the generated code (its functions' arguments and types)";
  return "";
}

bool is_valid_identifier(const std::string& name) { return identifier_problem(name).empty(); }

std::string sha256_hex(const std::string& bytes) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  EVP_Digest(bytes.data(), bytes.size(), digest, &len, EVP_sha256(), nullptr);
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (unsigned i = 0; i < len; ++i) {
    out += hex[digest[i] >> 4];
    out += hex[digest[i] & 15];
  }
  return out;
}

int Model::coordinate_index(const std::string& n) const {
  for (int i = 0; i < size(); ++i)
    if (coordinates[i].name == n) return i;
  return -1;
}

GiNaC::exmap Model::structural_zeros() const {
  GiNaC::exmap m;
  for (const auto& [name, v] : parameter_set.values)
    if (v == 0.0 && parameters.count(name)) m[parameters.at(name)] = 0;
  return m;
}

GiNaC::exmap Model::parameter_values() const {
  GiNaC::exmap m;
  for (const auto& [name, v] : parameter_set.values)
    if (parameters.count(name)) m[parameters.at(name)] = exact_decimal(v);
  return m;
}

std::vector<std::string> Model::free_parameters() const {
  std::vector<std::string> out;
  for (const auto& n : parameter_order)
    if (parameter_set.values.at(n) != 0.0) out.push_back(n);
  return out;
}

Model load_model(const std::string& path, const std::string& requested_variant, const std::string& requested_set) {
  return load_model_text(read_file(path), path, requested_variant, requested_set);
}

Model load_model_text(const std::string& text, const std::string& path, const std::string& requested_variant,
                      const std::string& requested_set) {
  const Context ctx{path};
  const YAML::Node root = read_document(ctx, text);
  const std::string name = model_name(ctx, root);
  const Parameters parameters = read_parameters(ctx, root, requested_set);
  const Expressions expressions(ctx, parameters);
  const ex gravity = expressions.expr(require(ctx, root, "", "gravity"), "gravity");
  const Bodies bodies = read_bodies(ctx, root, body_nodes_of(ctx, root), parameters, expressions);
  const Variants variants = read_variants(ctx, root, bodies);
  const std::string variant = chosen_name(ctx, root, "variant", "variant", variants.names, requested_variant);
  require_every_parameter_used(ctx, root, used_parameters(expressions, bodies));

  // The whole file is checked: the model of the chosen variant and set.
  Model model;
  model.name = name;
  model.file = path;
  model.file_hash = sha256_hex(text);
  model.gravity = gravity;
  model.parameters = parameters.symbols;
  model.parameter_order = parameters.order;
  model.parameter_set_names = parameters.set_names;
  model.parameter_set = parameters.chosen;
  model.variant_names = variants.names;
  model.variant = variant;
  add_tree(bodies, variants.specs.at(variant), model);
  fold_structural_zeros(model);
  return model;
}

}  // namespace ttgen
