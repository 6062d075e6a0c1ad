// Compiled equations of any model file, at run time: derived, emitted as the C++ header `ttgen
// derive` writes, compiled into a shared object by the C++ compiler the project was built with (or
// $CXX) and loaded, the way CasADi's and Pinocchio's code generators do. The objects are cached
// under $XDG_CACHE_HOME/ttgen (else ~/.cache/ttgen) by a content hash of everything that decides
// them: the model file's bytes, variant, rules, parameter set, run-time parameters or not, the
// ttgen program itself, the compiler's identity and its flags. An entry is built in a private
// folder and renamed into place, so two processes building the same entry both succeed and an
// interruption or a failing compiler leaves nothing half-built behind.
#pragma once

#include "model.hpp"
#include "rules.hpp"

#include <memory>
#include <string>
#include <vector>

namespace ttgen::experiments {

// One loaded shared object. Every function takes the parameter values first: nullptr for an object
// with the values baked in, else parameter_values()'s layout (parameter_names()).
class CompiledEquations {
 public:
  using Outputs = void (*)(const double* params, const double* q, const double* qd, double* out);

  int size = 0;                          // coordinates
  Outputs mass_matrix = nullptr;         // n x n, row-major
  Outputs coriolis_times_qd = nullptr;   // C(q, qd) qd
  Outputs thrust = nullptr;              // f
  Outputs drag = nullptr;                // d
  Outputs gravity = nullptr;             // g
  std::vector<std::string> parameter_names;  // run-time parameters only: the Params struct's fields
  std::vector<double> parameter_values;      // their values in the model's parameter set
  std::string name;     // the header's name, e.g. twist_tilt_full_exact_cad
  std::string library;  // the cached shared object
  bool compiled_now = false;  // false: found in the cache

  CompiledEquations() = default;
  ~CompiledEquations();
  CompiledEquations(const CompiledEquations&) = delete;
  CompiledEquations& operator=(const CompiledEquations&) = delete;
  void* handle = nullptr;  // dlopen's
};

struct EquationsRequest {
  const Model* model = nullptr;  // loaded with its variant and parameter set
  std::string rules = "exact";   // as --rules
  bool runtime_parameters = false;
};

// Loads each request from the cache, deriving and compiling those it lacks first (the compilers run
// in parallel). Throws InputError naming the model when the compiler is missing or fails (with its
// first lines of output), or when the cache folder cannot be written.
std::vector<std::shared_ptr<const CompiledEquations>> load_compiled_equations(const std::vector<EquationsRequest>& requests);

// The cache: its folder, its entries (one line each for `ttgen cache list`) and emptying it.
std::string cache_dir();
struct CacheEntry {
  std::string key, description;  // description: model file, variant, rules, parameters, size
  long long bytes = 0;
};
std::vector<CacheEntry> cache_entries();
int clear_cache();  // returns the entries removed

}  // namespace ttgen::experiments
