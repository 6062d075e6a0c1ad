// What the experiments' commands (simulate, compare) share to write their results: numbers as
// text, shell quoting, and running gnuplot on a script in the output folder.
#pragma once

#include <cstddef>
#include <string>

namespace ttgen::experiments {

// The shortest text that reads back to the same double (CSV meant to be read again).
std::string exact_number(double v);
// printf's %.<digits>g (tables, CSV for plots).
std::string short_number(double v, int digits = 9);

// s left-aligned in a column of `width` characters (at least one space after it), for tables.
std::string pad(const std::string& s, size_t width);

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
