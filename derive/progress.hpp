// Long work says where it is. The stages name themselves and count their steps (body k of n,
// definition k of n); once a derivation has run for a while, the command line shows the current
// stage on stderr (one updating line on a terminal, a line per stage otherwise; never stdout).
// The same points check the process's memory against a limit and stop the work with an error
// that names the stage, instead of a kill by the system.
#pragma once

#include <stdexcept>
#include <string>

namespace ttgen::progress {

// Memory use passed the limit: a clear error, exit as for bad input (the input is too large).
struct MemoryLimitError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Options {
  double report_after_seconds = 2;  // silence for work shorter than this
  double max_memory_bytes = 0;      // resident memory limit; 0: none
  bool terminal_only = false;       // silent when stderr is not a terminal (a command's log stays clean)
};

// The reporting and the limit hold from start() to stop() (no-ops outside).
void start(const Options& options);
void stop();  // ends an updating line

void stage(const std::string& name);   // a new stage, its steps unknown
void step(long done, long total, const char* unit);  // within the stage: "body 3 of 30"

// The default limit: half the machine's physical memory, at most 8 GiB.
double default_max_memory_bytes();
// "12.0 GiB", "850 MiB": for messages.
std::string format_bytes(double bytes);

}  // namespace ttgen::progress
