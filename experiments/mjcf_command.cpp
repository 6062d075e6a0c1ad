// ttgen mjcf: the MJCF (MuJoCo) model of a variant and parameter set, from the same model file.
#include "commands.hpp"
#include "emit.hpp"
#include "mjcf.hpp"

#include <iostream>

namespace ttgen::experiments {

Command add_mjcf_command(CLI::App& app) {
  struct Flags {
    std::string model = "models/twist_tilt.yaml", variant, params, out;  // empty: the file's defaults
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* cmd = app.add_subcommand("mjcf", "write the MJCF model of a variant and parameter set");
  cmd->add_option("--model", flags->model, "model file")->capture_default_str();
  cmd->add_option("--variant", flags->variant, "variant (default: the file's default)");
  cmd->add_option("--params", flags->params, "parameter set (default: the file's default)");
  cmd->add_option("--out", flags->out, "output file (default: standard output)");
  return {cmd, [flags] {
            const Model model = load_model(flags->model, flags->variant, flags->params);
            const std::string xml = to_mjcf(model);
            if (flags->out.empty()) std::cout << xml;
            else write_atomically(flags->out, xml);
            return 0;
          }};
}

}  // namespace ttgen::experiments
