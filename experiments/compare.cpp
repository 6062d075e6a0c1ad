// Placeholder until the validation issue lands: registers nothing runnable.
#include "commands.hpp"

namespace ttgen::experiments {
Command add_compare_command(CLI::App&) { return {nullptr, nullptr}; }
}  // namespace ttgen::experiments
