#include "report.hpp"

#include "model.hpp"

#include <sys/wait.h>

#include <charconv>
#include <cmath>
#include <csignal>
#include <fstream>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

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

CsvWriter::CsvWriter(const std::string& path, const std::vector<std::string>& columns, int digits)
    : path_(path), out_(path), columns_(columns.size()), digits_(digits) {
  for (size_t k = 0; k < columns.size(); ++k) out_ << (k ? "," : "") << columns[k];
  out_ << "\n";
}

CsvWriter& CsvWriter::operator<<(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%s%.*g", in_row_ ? "," : "", digits_, v);
  out_ << b;
  ++in_row_;
  return *this;
}

void CsvWriter::end_row() {
  if (in_row_ != columns_)
    throw std::logic_error(path_ + ": a row of " + std::to_string(in_row_) + " values for " + std::to_string(columns_) +
                           " columns");
  out_ << "\n";
  in_row_ = 0;
}

void CsvWriter::close() {
  out_.close();
  if (!out_) throw std::runtime_error("cannot write " + path_);
}

std::string gnuplot_page(const std::string& png, int w, int h) {
  std::string g;
  if (gnuplot_png_terminal() == "pngcairo")
    g += "set terminal pngcairo size " + std::to_string(w) + "," + std::to_string(h) + " font 'sans,10'\n";
  else
    g += "set terminal png size " + std::to_string(w) + "," + std::to_string(h) + "\n";
  // Tick labels as plain numbers (never 5x10^-5 beside 0.0001); a little room above and below.
  g += "set output '" + png + "'\nset datafile separator ','\nset grid\nset key outside right top font ',9'\n"
       "set format y '%g'\nset lmargin at screen 0.08\nset rmargin at screen 0.80\n"
       "set offsets 0, 0, graph 0.05, graph 0.05\nunset xlabel\n";
  const char* colors[8] = {"#0060ad", "#dd181f", "#009e73", "#e69f00", "#8c564b", "#9467bd", "#17becf", "#7f7f7f"};
  for (int i = 0; i < 8; ++i)
    g += "set style line " + std::to_string(i + 1) + " lc rgb '" + colors[i] + "' lw 2\nset style line " +
         std::to_string(i + 11) + " lc rgb '" + colors[i] + "' lw 1.5 dt 2\n";
  g += "set style line 9 lc rgb 'black' lw 1.5 dt 2\nset style line 10 lc rgb '#999999' lw 1.5\n";
  return g;
}

std::string figure_title(const std::string& figure, const std::string& run) {
  return " title \"" + figure + "\\n" + run + "\" noenhanced";
}

nlohmann::ordered_json json_number(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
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
