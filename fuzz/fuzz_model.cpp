// libFuzzer target: the bytes are a model file. load_model_text validates it; a valid model's
// smallest variant is derived (and checked). An InputError is the expected answer to bad input;
// any other exception escaping, a crash, a hang or a leak is a finding (scripts/fuzz).
#include "derivation.hpp"
#include "model.hpp"

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace {

// The names a mapping at the top level lists (variants, parameter sets), read leniently: the loader
// itself decides whether the file is valid; these only say what to ask it for.
std::vector<std::string> names_under(const std::string& text, const char* key) {
  std::vector<std::string> names;
  try {
    const YAML::Node root = YAML::Load(text);
    if (root.IsMap() && root[key] && root[key].IsMap())
      for (const auto& kv : root[key])
        if (kv.first.IsScalar()) names.push_back(kv.first.Scalar());
  } catch (const YAML::Exception&) {
  }
  if (names.empty()) names.push_back("none");  // still exercises the loader's own error path
  return names;
}

// Larger variants take seconds to derive; the fuzzer needs many executions per second. The
// derivation code is the same for every size, so a small model exercises all of it.
constexpr int kMaxDerivedDof = 4;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::vector<std::string> sets = names_under(text, "parameter_sets");
  try {
    std::optional<ttgen::Model> smallest;
    for (const std::string& variant : names_under(text, "variants")) {
      ttgen::Model m = ttgen::load_model_text(text, "fuzz.yaml", variant, sets.front());
      if (!smallest || m.size() < smallest->size()) smallest = std::move(m);
    }
    if (smallest && smallest->size() <= kMaxDerivedDof) ttgen::derive(*smallest, ttgen::parse_rule_set("exact"));
  } catch (const ttgen::InputError&) {
    // bad input, reported as such: fine
  }
  return 0;
}
