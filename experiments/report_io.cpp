#include "report_io.hpp"

#include <charconv>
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
  if (std::system(cmd.c_str()) != 0) {
    std::fprintf(stderr, "ttgen: warning: gnuplot failed on %s (see %s); plots may be missing\n", script.c_str(),
                 log.c_str());
    return false;
  }
  std::remove(log.c_str());
  return true;
}

}  // namespace ttgen::experiments
