// Loading and validating a model file (format: models/twist_tilt.yaml, documented there).
#include "model.hpp"

#include <openssl/evp.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Dense>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <functional>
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

std::string scalar_text(const YAML::Node& n) {
  std::ostringstream os;
  os << n;
  return os.str();
}

void check_keys(const Context& ctx, const YAML::Node& node, const std::string& key,
                const std::set<std::string>& allowed) {
  if (!node.IsMap()) ctx.fail(key, "expected a mapping");
  for (const auto& kv : node) {
    const std::string k = kv.first.as<std::string>();
    if (!allowed.count(k)) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      ctx.fail(key + "." + k, "unknown key (expected one of: " + list + ")");
    }
  }
}

YAML::Node require(const Context& ctx, const YAML::Node& node, const std::string& key,
                   const std::string& child) {
  if (!node[child]) ctx.fail(key + "." + child, "missing key");
  return node[child];
}

const std::set<std::string> kCppReserved = {
    "alignas", "alignof", "and", "asm", "auto", "bool", "break", "case", "catch", "char", "class",
    "const", "constexpr", "const_cast", "continue", "decltype", "default", "delete", "do", "double",
    "dynamic_cast", "else", "enum", "explicit", "export", "extern", "false", "float", "for",
    "friend", "goto", "if", "inline", "int", "long", "mutable", "namespace", "new", "noexcept",
    "not", "nullptr", "operator", "or", "private", "protected", "public", "register",
    "reinterpret_cast", "return", "short", "signed", "sizeof", "static", "static_assert",
    "static_cast", "struct", "switch", "template", "this", "throw", "true", "try", "typedef",
    "typeid", "typename", "union", "unsigned", "using", "virtual", "void", "volatile", "while",
    "xor", "std", "T", "q", "qd", "p", "out", "M", "C", "Cqd", "f", "d", "g", "Params", "main"};

// Names the emitted code itself uses for locals: temporaries t<k>, sin/cos s_<q>/c_<q>, speeds
// <q>_dot. A model name of that shape could collide, so it is refused.
bool collides_with_generated(const std::string& name) {
  static const std::regex generated(R"((t[0-9]+)|([sc]_.*)|(.*_dot)|(__.*)|(_[A-Z].*))");
  return std::regex_match(name, generated);
}

class Parser {
 public:
  Parser(const Context& ctx, const std::map<std::string, realsymbol>& params) : ctx_(ctx) {
    for (const auto& [name, sym] : params) table_[name] = sym;
  }
  // Parses a numeric or symbolic expression over the declared parameters.
  ex expr(const YAML::Node& n, const std::string& key) const {
    if (!n || !n.IsScalar()) ctx_.fail(key, "expected a number or an expression in the parameters");
    const std::string text = n.as<std::string>();
    try {
      GiNaC::parser reader(table_, /*strict=*/true);
      ex e = reader(text);
      // The parser reads "0.5" as an inexact float: make every number an exact rational so no
      // inexact exponent or coefficient enters the derivation (GiNaC's C printer trap).
      return rationalize(e);
    } catch (const std::exception& err) {
      ctx_.fail(key, "cannot read '" + text + "' as an expression in the declared parameters (" +
                         err.what() + ")");
    }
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
      return x.is_rational() ? e : decimal_to_rational(x.to_double());
    }
    return e.map([](const ex& s) { return rationalize(s); });
  }
  // The shortest decimal that round-trips v, as an exact rational (0.1 -> 1/10).
  static ex decimal_to_rational(double v) {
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
    std::string s = n.as<std::string>();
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
    for (const auto& kv : n) out[kv.first.as<std::string>()] = instantiate(kv.second, vars);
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

// Gathers the parameter names used anywhere in the file's expressions and the sets' values.
std::map<std::string, std::map<std::string, double>> read_parameter_sets(const Context& ctx,
                                                                           const YAML::Node& root) {
  const YAML::Node sets = require(ctx, root, "", "parameter_sets");
  if (!sets.IsMap() || sets.size() == 0) ctx.fail("parameter_sets", "expected a mapping of named sets");
  std::map<std::string, std::map<std::string, double>> raw;
  std::map<std::string, std::string> inherit;
  for (const auto& kv : sets) {
    const std::string set = kv.first.as<std::string>();
    if (!kv.second.IsMap()) ctx.fail("parameter_sets." + set, "expected a mapping name: value");
    for (const auto& p : kv.second) {
      const std::string name = p.first.as<std::string>();
      const std::string key = "parameter_sets." + set + "." + name;
      if (name == "inherit") {
        inherit[set] = p.second.as<std::string>();
        continue;
      }
      if (!is_valid_identifier(name)) ctx.fail(key, "expected a C++ identifier as parameter name");
      try {
        size_t used = 0;
        const std::string text = p.second.as<std::string>();
        const double v = std::stod(text, &used);
        if (used != text.size() || !std::isfinite(v)) throw std::invalid_argument(text);
        raw[set][name] = v;
      } catch (const std::exception&) {
        ctx.fail(key, "expected a finite number, got '" + scalar_text(p.second) + "'");
      }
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
  for (const auto& kv : sets) resolved[kv.first.as<std::string>()] = resolve(kv.first.as<std::string>(), 0);
  return resolved;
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

}  // namespace

ex exact_decimal(double v) { return Parser::decimal_to_rational(v); }

bool is_valid_identifier(const std::string& name) {
  static const std::regex id("[A-Za-z_][A-Za-z0-9_]*");
  return std::regex_match(name, id) && !kCppReserved.count(name) && name.size() <= 64;
}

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

Model load_model(const std::string& path, const std::string& requested_variant,
                 const std::string& requested_set) {
  const Context ctx{path};
  const std::string text = read_file(path);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(path + ": malformed YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (!root.IsMap()) ctx.fail("(top level)", "expected a mapping");
  check_keys(ctx, root, "(top level)",
             {"name", "gravity", "base_body", "bodies", "templates", "instances", "variants",
              "parameter_sets", "defaults"});
  // What an empty --variant / --params chooses: `defaults`, else the first declared.
  const YAML::Node defaults = root["defaults"];
  if (defaults) check_keys(ctx, defaults, "defaults", {"variant", "params"});
  const auto default_of = [&](const char* key, const std::vector<std::string>& declared) {
    if (defaults && defaults[key]) {
      if (!defaults[key].IsScalar()) ctx.fail(std::string("defaults.") + key, "expected a name");
      const std::string name = defaults[key].as<std::string>();
      if (std::find(declared.begin(), declared.end(), name) == declared.end())
        ctx.fail(std::string("defaults.") + key, "'" + name + "' is not declared in the file");
      return name;
    }
    return declared.front();
  };

  Model model;
  model.file = path;
  model.file_hash = sha256_hex(text);
  model.name = require(ctx, root, "", "name").as<std::string>();
  if (!is_valid_identifier(model.name)) ctx.fail("name", "expected a C++ identifier");

  // Parameters: every name a set gives a value to. All sets must define the same names.
  const auto sets = read_parameter_sets(ctx, root);
  for (const auto& kv : root["parameter_sets"]) {  // declaration order: the first is the default
    const std::string set = kv.first.as<std::string>();
    if (!is_valid_identifier(set)) ctx.fail("parameter_sets." + set, "expected a C++ identifier as set name");
    model.parameter_set_names.push_back(set);
  }
  const std::string set_name = requested_set.empty() ? default_of("params", model.parameter_set_names) : requested_set;
  if (!sets.count(set_name))
    throw InputError(path + ": parameter set '" + set_name + "' is not defined (--params expects one of: " +
                     [&] { std::string s; for (auto& n : model.parameter_set_names) s += (s.empty() ? "" : ", ") + n; return s; }() + ")");
  // The parameters are every name any set gives a value to; each set must give all of them.
  // Declaration order: first appearance in the file.
  for (const auto& kv : root["parameter_sets"]) {
    const std::string set = kv.first.as<std::string>();
    for (const auto& p : kv.second) {
      const std::string name = p.first.as<std::string>();
      if (name != "inherit" && !model.parameters.count(name)) {
        model.parameters.emplace(name, realsymbol(name));
        model.parameter_order.push_back(name);
      }
    }
  }
  for (const auto& kv : root["parameter_sets"]) {
    const std::string set = kv.first.as<std::string>();
    for (const auto& name : model.parameter_order)
      if (!sets.at(set).count(name)) ctx.fail("parameter_sets." + set + "." + name, "missing value");
  }
  model.parameter_set = ParameterSet{set_name, sets.at(set_name)};
  const Parser parse(ctx, model.parameters);
  model.gravity = parse.expr(require(ctx, root, "", "gravity"), "gravity");

  // Bodies: the plain list, then template instances appended in order.
  std::vector<std::pair<YAML::Node, std::string>> body_nodes;  // node, key path for messages
  const YAML::Node bodies = require(ctx, root, "", "bodies");
  if (!bodies.IsSequence()) ctx.fail("bodies", "expected a list");
  for (size_t i = 0; i < bodies.size(); ++i) body_nodes.emplace_back(bodies[i], "bodies[" + std::to_string(i) + "]");
  if (root["instances"]) {
    const YAML::Node templates = require(ctx, root, "", "templates");
    const YAML::Node instances = root["instances"];
    if (!instances.IsSequence()) ctx.fail("instances", "expected a list");
    for (size_t k = 0; k < instances.size(); ++k) {
      const std::string key = "instances[" + std::to_string(k) + "]";
      const YAML::Node inst = instances[k];
      check_keys(ctx, inst, key, {"template", "i", "parent", "mount_yaw_deg", "spin"});
      const std::string tname = require(ctx, inst, key, "template").as<std::string>();
      if (!templates[tname]) ctx.fail(key + ".template", "unknown template '" + tname + "'");
      const std::map<std::string, std::string> vars = {
          {"i", require(ctx, inst, key, "i").as<std::string>()},
          {"parent", require(ctx, inst, key, "parent").as<std::string>()}};
      const YAML::Node chain = templates[tname];
      if (!chain.IsSequence()) ctx.fail("templates." + tname, "expected a list of bodies");
      for (size_t b = 0; b < chain.size(); ++b) {
        YAML::Node node = instantiate(chain[b], vars);
        if (b == 0 && inst["mount_yaw_deg"]) node["mount_yaw_deg"] = inst["mount_yaw_deg"];
        if (inst["spin"]) node["spin"] = inst["spin"];
        body_nodes.emplace_back(node, key + " (templates." + tname + "[" + std::to_string(b) + "])");
      }
    }
  }

  // Variant: fixed coordinates and removed subtrees.
  const YAML::Node variants = require(ctx, root, "", "variants");
  if (!variants.IsMap()) ctx.fail("variants", "expected a mapping");
  for (const auto& kv : variants) {
    const std::string name = kv.first.as<std::string>();
    // Variant and parameter-set names become part of generated file and namespace names.
    if (!is_valid_identifier(name)) ctx.fail("variants." + name, "expected a C++ identifier as variant name");
    model.variant_names.push_back(name);
  }
  if (model.variant_names.empty()) ctx.fail("variants", "expected at least one variant");
  const std::string variant_name = requested_variant.empty() ? default_of("variant", model.variant_names) : requested_variant;
  if (!variants[variant_name]) {
    std::string list;
    for (const auto& v : model.variant_names) list += (list.empty() ? "" : ", ") + v;
    throw InputError(path + ": variant '" + variant_name + "' is not defined (--variant expects one of: " + list + ")");
  }
  model.variant = variant_name;
  const YAML::Node variant = variants[variant_name];
  const std::string vkey = "variants." + variant_name;
  check_keys(ctx, variant, vkey, {"fixed", "remove"});
  std::set<std::string> fixed, removed;
  for (const auto& f : variant["fixed"]) fixed.insert(f.as<std::string>());
  for (const auto& r : variant["remove"]) removed.insert(r.as<std::string>());

  std::map<std::string, int> body_index;
  std::set<std::string> seen_coordinates, seen_bodies, removed_bodies;
  for (const auto& [node, key] : body_nodes) {
    check_keys(ctx, node, key,
               {"name", "parent", "origin", "mount_yaw_deg", "joint", "mass", "com", "inertia",
                "propeller", "spin"});
    Body body;
    body.name = require(ctx, node, key, "name").as<std::string>();
    if (!is_valid_identifier(body.name)) ctx.fail(key + ".name", "expected a C++ identifier, got '" + body.name + "'");
    if (seen_bodies.count(body.name)) ctx.fail(key + ".name", "duplicate body name '" + body.name + "'");
    seen_bodies.insert(body.name);
    const std::string parent = require(ctx, node, key, "parent").as<std::string>();
    if (parent != "world" && !seen_bodies.count(parent))
      ctx.fail(key + ".parent", "unknown body '" + parent + "' (parents must come before children)");
    if (removed.count(body.name) || removed_bodies.count(parent)) {
      removed_bodies.insert(body.name);
      continue;
    }
    body.parent = parent == "world" ? -1 : body_index.at(parent);
    body.origin = node["origin"] ? parse.vec3(node["origin"], key + ".origin") : Vec3{0, 0, 0};
    double yaw = 0;
    if (node["mount_yaw_deg"]) {
      try {
        yaw = node["mount_yaw_deg"].as<double>();
      } catch (const YAML::Exception&) {
        ctx.fail(key + ".mount_yaw_deg", "expected a number of degrees");
      }
    }
    body.R_parent_mount = rotation_z_degrees(yaw);

    const YAML::Node joint = require(ctx, node, key, "joint");
    const std::string jkey = key + ".joint";
    check_keys(ctx, joint, jkey, {"type", "axis", "coordinate", "actuated", "fast", "torque_limit", "range"});
    const std::string type = require(ctx, joint, jkey, "type").as<std::string>();
    if (type == "revolute") body.joint = JointType::Revolute;
    else if (type == "prismatic") body.joint = JointType::Prismatic;
    else if (type == "fixed") body.joint = JointType::Fixed;
    else ctx.fail(jkey + ".type", "expected revolute, prismatic or fixed, got '" + type + "'");
    if (body.joint != JointType::Fixed) {
      const YAML::Node axis = require(ctx, joint, jkey, "axis");
      if (!axis.IsSequence() || axis.size() != 3) ctx.fail(jkey + ".axis", "expected a list of 3 numbers");
      double norm = 0;
      for (int i = 0; i < 3; ++i) {
        try {
          body.axis[i] = axis[i].as<double>();
        } catch (const YAML::Exception&) {
          ctx.fail(jkey + ".axis[" + std::to_string(i) + "]", "expected a number");
        }
        norm += body.axis[i] * body.axis[i];
      }
      // Axes along a frame axis keep the rotation exact; others must be unit vectors.
      if (std::abs(norm - 1.0) > 1e-12) ctx.fail(jkey + ".axis", "expected a unit vector");
      const std::string cname = require(ctx, joint, jkey, "coordinate").as<std::string>();
      if (!is_valid_identifier(cname) || collides_with_generated(cname))
        ctx.fail(jkey + ".coordinate", "expected a C++ identifier not of the forms t<k>, s_*, c_*, *_dot, got '" + cname + "'");
      if (seen_coordinates.count(cname) || model.parameters.count(cname))
        ctx.fail(jkey + ".coordinate", "duplicate name '" + cname + "'");
      seen_coordinates.insert(cname);
      if (fixed.count(cname)) {
        fixed.erase(cname);
        body.joint = JointType::Fixed;  // locked at 0
      } else {
        Coordinate c{cname, body.joint, realsymbol(cname), realsymbol(cname + "_dot"),
                     realsymbol("s_" + cname), realsymbol("c_" + cname)};
        c.actuated = joint["actuated"] && joint["actuated"].as<bool>();
        c.fast = joint["fast"] && joint["fast"].as<bool>();
        if (joint["torque_limit"]) {
          c.torque_limit = joint["torque_limit"].as<std::string>();
          if (!model.parameters.count(c.torque_limit))
            ctx.fail(jkey + ".torque_limit", "unknown parameter '" + c.torque_limit + "'");
        }
        if (node["spin"]) {
          const int spin = node["spin"].as<int>();
          if (spin != 1 && spin != -1) ctx.fail(key + ".spin", "expected +1 or -1");
          c.spin = spin;
        }
        c.range = body.joint == JointType::Revolute ? std::array<double, 2>{-M_PI, M_PI} : std::array<double, 2>{-1.0, 1.0};
        if (joint["range"]) {
          const YAML::Node r = joint["range"];
          bool ok = r.IsSequence() && r.size() == 2 && r[0].IsScalar() && r[1].IsScalar();
          try {
            if (ok) c.range = {r[0].as<double>(), r[1].as<double>()};
          } catch (const YAML::Exception&) {
            ok = false;
          }
          if (!ok || !std::isfinite(c.range[0]) || !std::isfinite(c.range[1]) || !(c.range[0] < c.range[1]))
            ctx.fail(jkey + ".range", "expected [low, high], two finite numbers with low < high");
        }
        body.coordinate = static_cast<int>(model.coordinates.size());
        model.coordinates.push_back(c);
      }
    }

    if (node["mass"]) {
      body.massless = false;
      body.mass = parse.expr(node["mass"], key + ".mass");
      body.com = parse.vec3(require(ctx, node, key, "com"), key + ".com");
      body.inertia = parse.mat3(require(ctx, node, key, "inertia"), key + ".inertia");
      const GiNaC::exmap values = model.parameter_values();
      const ex m = body.mass.subs(values).evalf();
      if (!GiNaC::is_a<numeric>(m) || GiNaC::ex_to<numeric>(m).to_double() <= 0)
        ctx.fail(key + ".mass", "expected a positive mass in parameter set '" + set_name + "', got " +
                                   [&] { std::ostringstream os; os << m; return os.str(); }());
      check_inertia(ctx, key + ".inertia", body.inertia, values);
    } else if (node["com"] || node["inertia"]) {
      ctx.fail(key + ".mass", "missing key (a body with com/inertia needs a mass)");
    }
    if (node["propeller"]) {
      const YAML::Node p = node["propeller"];
      check_keys(ctx, p, key + ".propeller", {"thrust", "drag"});
      if (body.joint != JointType::Revolute) ctx.fail(key + ".propeller", "a propeller needs a revolute joint");
      body.propeller = Propeller{parse.expr(require(ctx, p, key + ".propeller", "thrust"), key + ".propeller.thrust"),
                                 parse.expr(require(ctx, p, key + ".propeller", "drag"), key + ".propeller.drag")};
      for (const ex& k : {body.propeller->thrust, body.propeller->drag}) {
        const ex v = k.subs(model.parameter_values()).evalf();
        if (!GiNaC::is_a<numeric>(v) || GiNaC::ex_to<numeric>(v).to_double() < 0)
          ctx.fail(key + ".propeller", "expected non-negative thrust and drag coefficients");
      }
    }
    body_index[body.name] = static_cast<int>(model.bodies.size());
    model.bodies.push_back(body);
  }
  for (const auto& f : fixed) ctx.fail(vkey + ".fixed", "unknown coordinate '" + f + "'");
  for (const auto& r : removed)
    if (!seen_bodies.count(r)) ctx.fail(vkey + ".remove", "unknown body '" + r + "'");

  const std::string base = root["base_body"] ? root["base_body"].as<std::string>() : "";
  if (!base.empty()) {
    if (!body_index.count(base)) ctx.fail("base_body", "unknown body '" + base + "'");
    model.base_body = body_index.at(base);
  }
  if (model.coordinates.empty()) ctx.fail(vkey, "the variant leaves no coordinates");
  return model;
}

}  // namespace ttgen
