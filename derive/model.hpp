// Stage 0: the model description — a tree of rigid bodies joined by 1-DOF joints, its coordinates
// and parameter symbols. Built once from a model file and a variant, never modified afterwards
// (Pinocchio's Model / MuJoCo's mjModel); every later stage reads it and returns its own results.
#pragma once

#include <ginac/ginac.h>

#include <array>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace ttgen {

using GiNaC::ex;
using Vec3 = std::array<ex, 3>;
using Mat3 = std::array<Vec3, 3>;  // row-major: m[row][col]

// Bad user input (model file, flags). The message names the file, key or flag and what was
// expected; the command line turns it into a nonzero exit before anything is written.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

enum class JointType { Revolute, Prismatic, Fixed };

// One generalized coordinate. Angles enter the equations only through the symbols s_q = sin q and
// c_q = cos q, so each sin/cos is one symbol (computed once by the emitted code) and
// c^2 + s^2 = 1 can be applied exactly when an expression must be tested for zero.
struct Coordinate {
  std::string name;          // e.g. "alpha1"; also the C++ local in emitted code
  JointType type = JointType::Revolute;
  GiNaC::realsymbol q, qd;   // position and speed
  GiNaC::realsymbol qdd;     // acceleration (inverse dynamics)
  GiNaC::realsymbol s, c;    // sin q and cos q (revolute only)
  bool actuated = false;
  bool fast = false;         // a propeller: spins orders of magnitude faster than the rest
  int spin = 1;              // nominal spin direction of a fast joint about its axis (+1 or -1)
  std::string torque_limit;  // parameter name of the motor's torque limit, if actuated
  // Range of motion the checks and tests sample (rad or m): the file's `range`, else +-pi for an
  // angle and +-1 m for a slide. The pitch of Z-Y-X angles stays away from its singularity at +-90 deg.
  std::array<double, 2> range{0, 0};
};

struct Propeller {
  ex thrust;  // c_p: thrust c_p*qd^2 along the joint axis, at the body origin (the hub)
  ex drag;    // c_t: drag torque -c_t*qd*|qd| about the joint axis
};

struct Body {
  std::string name;
  int parent = -1;          // index into Model::bodies, -1 for the world
  Vec3 origin;              // joint pivot in the parent's frame
  Mat3 R_parent_mount;      // constant rotation applied before the joint
  JointType joint = JointType::Fixed;
  std::array<double, 3> axis{0, 0, 1};  // unit joint axis in the body frame
  int coordinate = -1;      // index into Model::coordinates, -1 for a fixed joint
  bool massless = true;
  ex mass;
  Vec3 com;                 // centre of mass in the body frame
  Mat3 inertia;             // about the centre of mass, in the body frame
  std::optional<Propeller> propeller;
};

// A named set of parameter values. Values exactly 0 are structural zeros: folded into the model's
// bodies when it is loaded (the ideal geometry has no products of inertia), all others stay symbols.
struct ParameterSet {
  std::string name;
  std::map<std::string, double> values;
};

struct Model {
  std::string name, file, file_hash, variant;
  std::vector<Body> bodies;                 // parents before children
  std::vector<Coordinate> coordinates;      // model order
  std::map<std::string, GiNaC::realsymbol> parameters;
  std::vector<std::string> parameter_order;  // declaration order (deterministic output)
  ParameterSet parameter_set;               // the chosen set
  std::vector<std::string> parameter_set_names;  // declaration order; the first is the default
  std::vector<std::string> variant_names;        // declaration order; the first is the default
  ex gravity;                               // g0, acting along -z of N
  int base_body = -1;

  int size() const { return static_cast<int>(coordinates.size()); }
  int coordinate_index(const std::string& name) const;
  // Substitution of the structural zeros of the chosen parameter set.
  GiNaC::exmap structural_zeros() const;
  // Substitution of every parameter by its value in the chosen set.
  GiNaC::exmap parameter_values() const;
  // The parameters that remain symbols in the derived expressions, in declaration order.
  std::vector<std::string> free_parameters() const;
};

// Reads and validates a model file, restricted to a variant, with a parameter set chosen. The whole
// file is validated whatever variant and set are chosen: every body, every variant, every set. An
// empty name chooses the file's default: its `defaults`, else the variant and set declared first.
Model load_model(const std::string& path, const std::string& variant = "", const std::string& parameter_set = "");
// The same from the file's bytes; `file` only names it in messages and provenance (the fuzzer).
Model load_model_text(const std::string& text, const std::string& file, const std::string& variant = "",
                      const std::string& parameter_set = "");

// True for a name that can be used verbatim as a C++ identifier in emitted code.
bool is_valid_identifier(const std::string& name);
// Why a name cannot be such an identifier ("" if it can): its form, a keyword, or reserved.
std::string identifier_problem(const std::string& name);

// The shortest decimal that round-trips v, as an exact rational (0.1 -> 1/10): numbers stay exact
// through the derivation, so no inexact exponent or coefficient can reach the C printer.
ex exact_decimal(double v);

// SHA-256 of a file's bytes, hex (provenance of generated code).
std::string sha256_hex(const std::string& bytes);

}  // namespace ttgen
