// ttgen cache list|clear|build: the run-time compiled equations' cache (compiled_equations.hpp).
#include "commands.hpp"
#include "compiled_equations.hpp"

#include <cstdio>

namespace ttgen::experiments {

Command add_cache_command(CLI::App& app) {
  struct Flags {
    std::string action, model = "models/twist_tilt.yaml", variant, rules = "exact", params;
    bool runtime = false;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* cmd = app.add_subcommand("cache", "the compiled equations of run-time models: list, clear, or build one entry");
  cmd->add_option("action", flags->action, "list (one entry a line), clear (remove every entry), build (compile one)")
      ->required()
      ->check(CLI::IsMember({"list", "clear", "build"}));
  cmd->add_option("--model", flags->model, "build: model file")->capture_default_str();
  cmd->add_option("--variant", flags->variant, "build: variant (default: the file's default)");
  cmd->add_option("--rules", flags->rules, "build: rule set")->capture_default_str();
  cmd->add_option("--params", flags->params, "build: parameter set (default: the file's default)");
  cmd->add_flag("--runtime-params", flags->runtime, "build: parameters passed at run time");
  return {cmd, [flags] {
            if (flags->action == "list") {
              const auto entries = cache_entries();
              for (const CacheEntry& e : entries)
                std::printf("%s  %6lld KB  %s\n", e.key.c_str(), e.bytes / 1024, e.description.c_str());
              std::printf("%zu entr%s in %s\n", entries.size(), entries.size() == 1 ? "y" : "ies", cache_dir().c_str());
            } else if (flags->action == "clear") {
              const int n = clear_cache();
              std::printf("removed %d entr%s from %s\n", n, n == 1 ? "y" : "ies", cache_dir().c_str());
            } else {
              const Model model = load_model(flags->model, flags->variant, flags->params);
              const auto e = load_compiled_equations({{&model, flags->rules, flags->runtime}});
              std::printf("%s %s\n", e[0]->compiled_now ? "compiled" : "cached  ", e[0]->library.c_str());
            }
            return 0;
          }};
}

}  // namespace ttgen::experiments
