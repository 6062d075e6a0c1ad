// Stage 6: emission. Each equation becomes a straight-line Program (CSE), printed as C++ through
// the mustache template in templates/; the file is written atomically.
#pragma once

#include "derivation.hpp"
#include "program.hpp"

namespace ttgen {

enum class Language { Cpp, C };
// "cpp" or "c"; anything else is bad input (InputError naming --language).
Language parse_language(const std::string& name);

struct EmitOptions {
  bool runtime_parameters = false;  // take a Params struct instead of baking the values in
  std::string template_dir;         // holds dynamics.hpp.mustache (C: dynamics.h/.c.mustache)
  std::string command;              // the command line that regenerates the file (provenance)
  Language language = Language::Cpp;
};

struct EmittedFunction {
  std::string name;
  OpCount ops;
  int temporaries = 0;
  int trig = 0;  // sin/cos evaluations
};

struct EmitResult {
  std::string file_name;  // e.g. twist_tilt_quarter_thesis_ch3_ideal.hpp (C: .h)
  std::string text;
  std::string source_name;  // C only: the .c file beside the header (empty for C++)
  std::string source_text;
  std::vector<EmittedFunction> functions;
};

extern const char* const kGeneratorVersion;

std::string generated_name(const Derivation& d, bool runtime_parameters);  // without extension
std::string generated_name(const Model& model, const RuleSet& rules, bool runtime_parameters);
// The files render() writes for that name: NAME.hpp, or NAME.h and NAME.c.
std::vector<std::string> generated_files(const std::string& name, Language language);
EmitResult render(const Derivation& d, const EmitOptions& options);
// --templates if given, else the installed ones beside the program (<prefix>/bin/ttgen ->
// <prefix>/share/ttgen/templates: the install can move), else the source tree's, fixed at build
// time (the build tree's program).
std::string find_template_dir(const std::string& flag = "");
// Writes text to path via a temporary file and rename, so a reader never sees a partial file. A
// file that already holds exactly `text` is left untouched (its time stamp too, so a build that
// depends on it does not redo its work). A directory at path is refused with an InputError.
void write_atomically(const std::string& path, const std::string& text);

}  // namespace ttgen
