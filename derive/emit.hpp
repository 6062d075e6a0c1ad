// Stage 6: emission. Each equation becomes a straight-line Program (CSE), printed as C++ through
// the mustache template in templates/; the file is written atomically.
#pragma once

#include "derivation.hpp"
#include "program.hpp"

namespace ttgen {

struct EmitOptions {
  bool runtime_parameters = false;  // take a Params struct instead of baking the values in
  std::string template_dir;         // holds dynamics.hpp.mustache
  std::string command;              // the command line that regenerates the file (provenance)
};

struct EmittedFunction {
  std::string name;
  OpCount ops;
  int temporaries = 0;
  int trig = 0;  // sin/cos evaluations
};

struct EmitResult {
  std::string file_name;  // e.g. twist_tilt_quarter_thesis_ch3_ideal.hpp
  std::string text;
  std::vector<EmittedFunction> functions;
};

extern const char* const kGeneratorVersion;

std::string generated_name(const Derivation& d, bool runtime_parameters);  // without extension
EmitResult render(const Derivation& d, const EmitOptions& options);
// Writes text to path via a temporary file and rename, so a reader never sees a partial file.
void write_atomically(const std::string& path, const std::string& text);

}  // namespace ttgen
