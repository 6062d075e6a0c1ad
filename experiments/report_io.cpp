#include "report_io.hpp"

#include "model.hpp"

#include <sys/wait.h>

#include <charconv>
#include <csignal>
#include <fstream>
#include <cstdio>
#include <cstdlib>

namespace ttgen::experiments {

std::string exact_number(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string short_number(double v, int digits) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

std::string pad(const std::string& s, size_t width) {
  return s.size() >= width ? s + " " : s + std::string(width - s.size(), ' ');
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string gnuplot_png_terminal() {
  static const std::string terminal =
      std::system("gnuplot -e 'set terminal pngcairo' </dev/null >/dev/null 2>&1") == 0 ? "pngcairo" : "png";
  return terminal;
}

bool run_gnuplot(const std::string& dir, const std::string& script) {
  const std::string log = dir + "/gnuplot.log";
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
    std::fprintf(stderr, "ttgen: warning: gnuplot not found; no PNG written (run 'gnuplot %s' in the output "
                 "folder to make them)\n", script.c_str());
    return false;
  }
  const std::string cmd = "cd " + shell_quote(dir) + " && gnuplot " + shell_quote(script) + " > gnuplot.log 2>&1";
  const int status = std::system(cmd.c_str());
  // system() ignores SIGINT in this process while gnuplot runs: Ctrl-C ends gnuplot only. Passed
  // on, it ends the command as an interruption anywhere else would (output_dir.hpp).
  if (WIFSIGNALED(status) && (WTERMSIG(status) == SIGINT || WTERMSIG(status) == SIGTERM)) std::raise(WTERMSIG(status));
  if (WIFEXITED(status) && (WEXITSTATUS(status) == 128 + SIGINT || WEXITSTATUS(status) == 128 + SIGTERM))
    std::raise(WEXITSTATUS(status) - 128);  // the shell reports a signalled child as 128 + signal
  if (status != 0) {
    std::ifstream in(log);
    std::string first, line;
    for (int k = 0; k < 3 && std::getline(in, line); ++k) first += (first.empty() ? "" : " | ") + line;
    throw InputError("gnuplot failed on " + script + ": " + (first.empty() ? "no output" : first) +
                     " (the plots are part of the output; --no-plots leaves them out)");
  }
  std::remove(log.c_str());
  return true;
}

}  // namespace ttgen::experiments
