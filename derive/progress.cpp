#include "progress.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>

namespace ttgen::progress {
namespace {

using clock_type = std::chrono::steady_clock;

struct State {
  bool active = false;
  Options options;
  clock_type::time_point started, last_check, last_print;
  std::string stage;
  const char* unit = "";
  long done = 0, total = 0;
  bool terminal = false, line_open = false, stage_printed = false;
};
State state;

double seconds_since(clock_type::time_point t) { return std::chrono::duration<double>(clock_type::now() - t).count(); }

double resident_bytes() {
  std::ifstream statm("/proc/self/statm");
  long size = 0, resident = 0;
  statm >> size >> resident;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE));
}

std::string where() {
  std::string s = state.stage;
  if (state.total > 0) s += ": " + std::string(state.unit) + " " + std::to_string(state.done) + " of " + std::to_string(state.total);
  return s;
}

// Called at every stage and step: cheap unless 50 ms have passed since the last look.
void look() {
  if (!state.active || seconds_since(state.last_check) < 0.05) return;
  state.last_check = clock_type::now();
  if (state.options.max_memory_bytes > 0) {
    const double used = resident_bytes();
    if (used > state.options.max_memory_bytes) {
      stop();
      throw MemoryLimitError("memory use " + format_bytes(used) + " passed the limit of " +
                             format_bytes(state.options.max_memory_bytes) + " (--max-memory) while deriving, at " + where() +
                             ": the model is too large for this limit; raise it with --max-memory BYTES (K, M, G suffixes)");
    }
  }
  const double elapsed = seconds_since(state.started);
  if (elapsed < state.options.report_after_seconds || (state.options.terminal_only && !state.terminal)) return;
  if (state.terminal) {
    if (seconds_since(state.last_print) < 0.2 && state.line_open) return;
    std::fprintf(stderr, "\r\033[Kttgen: %.0f s, %s", elapsed, where().c_str());
    state.line_open = true;
  } else {
    // Plain lines for logs and pipes: one a stage (at its first count), and one every 5 s within
    // a long stage.
    if (state.stage_printed && seconds_since(state.last_print) < 5) return;
    std::fprintf(stderr, "ttgen: %.0f s, %s\n", elapsed, where().c_str());
    state.stage_printed = true;
  }
  std::fflush(stderr);
  state.last_print = clock_type::now();
}

}  // namespace

void start(const Options& options) {
  state = State{};
  state.active = true;
  state.options = options;
  state.started = state.last_check = state.last_print = clock_type::now();
  state.terminal = isatty(STDERR_FILENO);
}

void stop() {
  if (state.line_open) std::fprintf(stderr, "\r\033[K");
  state.active = false;
  state.line_open = false;
}

void stage(const std::string& name) {
  if (!state.active) return;
  state.stage = name;
  state.done = state.total = 0;
  state.stage_printed = false;
  state.last_check = state.last_print = clock_type::time_point{};  // look now: a new stage is worth a line
  if (state.terminal) look();  // a log gets the stage's line with its first count (step)
}

void step(long done, long total, const char* unit) {
  if (!state.active) return;
  state.done = done;
  state.total = total;
  state.unit = unit;
  if (!state.stage_printed) state.last_check = clock_type::time_point{};
  look();
}

double default_max_memory_bytes() {
  const double physical = static_cast<double>(sysconf(_SC_PHYS_PAGES)) * static_cast<double>(sysconf(_SC_PAGESIZE));
  const double cap = 8.0 * (1L << 30);
  return physical > 0 && physical / 2 < cap ? physical / 2 : cap;
}

std::string format_bytes(double bytes) {
  char buf[32];
  if (bytes >= (1L << 30)) std::snprintf(buf, sizeof buf, "%.1f GiB", bytes / (1L << 30));
  else std::snprintf(buf, sizeof buf, "%.0f MiB", bytes / (1L << 20));
  return buf;
}

}  // namespace ttgen::progress
