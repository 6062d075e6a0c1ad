// The one report writer of the experiments' commands (simulate, compare): numbers as text, CSV
// files, gnuplot pages with one look, running gnuplot in the output folder, and the last-line JSON's
// numbers.
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <fstream>
#include <string>
#include <vector>

namespace ttgen::experiments {

// The shortest text that reads back to the same double (CSV meant to be read again).
std::string exact_number(double v);
// printf's %.<digits>g (tables, CSV for plots).
std::string short_number(double v, int digits = 9);

// s left-aligned in a column of `width` characters (at least one space after it), for tables.
std::string pad(const std::string& s, size_t width);

// A CSV file: the column names, then rows of numbers, each the shortest %g text of `digits`
// significant digits (non-finite: nan, inf). A row with the wrong number of values is an error.
class CsvWriter {
 public:
  CsvWriter(const std::string& path, const std::vector<std::string>& columns, int digits = 9);
  CsvWriter& operator<<(double v);
  void end_row();
  void close();  // throws if the file could not be written

 private:
  std::string path_;
  std::ofstream out_;
  size_t columns_, in_row_ = 0;
  int digits_;
};

// The top of one gnuplot page: the PNG terminal (gnuplot_png_terminal) at w x h, the output file,
// CSV input, grid, the legend outside the panels, plain tick labels, and the line styles: 1-8 solid
// colours, 11-18 the same dashed (a set-point beside its response), 9 a dashed black reference, 10
// grey context.
std::string gnuplot_page(const std::string& png, int w, int h);
// A figure's title: what it shows on the first line, the run (model file, variant, options) on the
// second, not as gnuplot's enhanced text (an underscore in a file name is no subscript).
std::string figure_title(const std::string& figure, const std::string& run);

// A JSON number, or null where it is not finite.
nlohmann::ordered_json json_number(double v);

// s in single quotes for /bin/sh, embedded quotes escaped.
std::string shell_quote(const std::string& s);

// The PNG terminal gnuplot has: "pngcairo" (antialiased, UTF-8) if it can, else "png" (libgd).
// Asked once per process.
std::string gnuplot_png_terminal();

// Runs `gnuplot SCRIPT` in DIR, its output to DIR/gnuplot.log (removed on success). False, with
// a warning on stderr, if gnuplot is not installed (the script stays, to be run later). gnuplot
// failing is an InputError quoting its log; gnuplot ended by SIGINT or SIGTERM (a Ctrl-C) ends
// the command as the same interruption.
bool run_gnuplot(const std::string& dir, const std::string& script);

}  // namespace ttgen::experiments
