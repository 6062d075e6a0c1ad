// Placeholder until the quarter-copter control issue lands: registers nothing runnable.
#include "commands.hpp"

namespace ttgen::experiments {
Command add_simulate_command(CLI::App&) { return {nullptr, nullptr}; }
}  // namespace ttgen::experiments
