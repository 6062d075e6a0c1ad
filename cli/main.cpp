// ttgen: derives the twist-tilt copter's equations of motion and emits C++ (see README.md).
#include "commands.hpp"
#include "emit.hpp"
#include "progress.hpp"
#include "trajectory.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <iostream>
#include <sstream>
#include <sys/stat.h>
#include <unistd.h>

namespace {

using namespace ttgen;

// Empty --variant / --params: the model file's defaults (its `defaults`, else the first declared).
struct ModelFlags {
  std::string model = "models/twist_tilt.yaml";
  std::string variant;
  std::string rules = "exact";
  std::string params;
  std::string max_memory;     // empty: progress::default_max_memory_bytes()
  double progress_after = 2;  // seconds
};

// "512M", "8G", "1500000000": bytes; InputError naming the flag otherwise.
double parse_bytes(const std::string& flag, const std::string& text) {
  std::size_t end = 0;
  double v = 0;
  try {
    v = std::stod(text, &end);
  } catch (const std::exception&) {
    end = 0;
  }
  const std::string suffix = end ? text.substr(end) : "";
  const double unit = suffix.empty() ? 1 : suffix == "K" ? 1024.0 : suffix == "M" ? 1024.0 * 1024 : suffix == "G" ? 1024.0 * 1024 * 1024 : -1;
  if (end == 0 || unit < 0 || !(v > 0) || !std::isfinite(v))
    throw InputError(flag + ": '" + text + "' is not a size: expected a positive number of bytes, or one with K, M or G (512M, 8G)");
  return v * unit;
}

// mkdir -p.
void create_directories(const std::string& dir) {
  for (size_t slash = dir.find('/', 1);; slash = dir.find('/', slash + 1)) {
    const std::string prefix = dir.substr(0, slash);
    if (!prefix.empty() && ::mkdir(prefix.c_str(), 0777) != 0 && errno != EEXIST)
      throw InputError("--out: cannot create '" + prefix + "' (" + std::strerror(errno) + ")");
    if (slash == std::string::npos) return;
  }
}

// Progress on stderr and the memory limit, for the commands that derive.
void start_progress(const ModelFlags& f) {
  if (!(f.progress_after >= 0)) throw InputError("--progress-after: expected seconds >= 0");
  progress::start({f.progress_after, f.max_memory.empty() ? progress::default_max_memory_bytes() : parse_bytes("--max-memory", f.max_memory)});
}

void add_model_flags(CLI::App* cmd, ModelFlags& f) {
  cmd->add_option("--model", f.model, "model file")->capture_default_str();
  cmd->add_option("--variant", f.variant, "variant defined in the model file (default: the file's default)");
  cmd->add_option("--rules", f.rules, "exact | thesis-ch3 | thesis | RULE[,RULE...]")->capture_default_str();
  cmd->add_option("--params", f.params, "parameter set defined in the model file (default: the file's default)");
  cmd->add_option("--max-memory", f.max_memory,
                  "stop with an error when the derivation's memory passes this (512M, 8G; default: half the machine's "
                  "memory, at most 8G)");
  cmd->add_option("--progress-after", f.progress_after, "show the stage on stderr once deriving takes longer (seconds)")
      ->capture_default_str();
}

// "1, 2,3" -> numbers; the error names the flag and the expected length.
std::vector<double> parse_list(const std::string& flag, const std::string& text, int expected,
                               const Model& model) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      size_t used = 0;
      v.push_back(std::stod(item, &used));
      while (used < item.size() && std::isspace(static_cast<unsigned char>(item[used]))) ++used;
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw InputError(flag + ": '" + item + "' is not a number");
    }
    if (!std::isfinite(v.back())) throw InputError(flag + ": '" + item + "' is not finite");
  }
  if (static_cast<int>(v.size()) != expected) {
    std::string names;
    for (const auto& c : model.coordinates) names += (names.empty() ? "" : ",") + c.name;
    throw InputError(flag + ": expected " + std::to_string(expected) + " comma-separated values (" + names +
                     "), got " + std::to_string(v.size()));
  }
  return v;
}

std::string json_number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

void print_checks(const Derivation& d) {
  const CheckReport& c = d.checks;
  std::printf("checks (%d sample states):\n", c.samples);
  std::printf("  M positive definite          %s (min eigenvalue %.3e)\n", c.M_positive_definite ? "yes" : "NO",
              c.M_min_eigenvalue);
  // A symbolic verdict is exact; the residual beside it is the numeric one at the sample states.
  if (c.skew_method == "symbolic")
    std::printf("  Mdot - 2C skew-symmetric     %s (%s symbolically; at %d states max |sym part|/max |Mdot| = %.2e)\n",
                c.skew ? "yes" : "NO", c.skew ? "proved" : "disproved", c.samples, c.skew_residual);
  else
    std::printf("  Mdot - 2C skew-symmetric     %s (%s; max |sym part|/max |Mdot| = %.2e)\n", c.skew ? "yes" : "NO",
                c.skew_method.c_str(), c.skew_residual);
  if (!c.skew)
    std::printf("    largest residual at (%s); %s\n", c.skew_worst_entry.c_str(),
                c.residual_from_dropped_terms ? "it equals 2 (C_dropped + C_dropped^T): the velocity products "
                                                "gyro-dominant-coupling dropped"
                                              : "origin not attributed to dropped terms");
}

int run_derive(const ModelFlags& f, const std::string& out_dir, bool runtime, const std::string& template_dir,
               const std::string& language_name, bool dry_run) {
  using clock = std::chrono::steady_clock;
  const Language language = parse_language(language_name);
  if (dry_run) {  // the input validated, the files named; nothing derived or written
    const Model model = load_model(f.model, f.variant, f.params);
    const RuleSet rules = parse_rule_set(f.rules);
    for (const auto& file : generated_files(generated_name(model, rules, runtime), language))
      std::printf("%s/%s\n", out_dir.c_str(), file.c_str());
    return 0;
  }
  // --out is created if missing, but only once the derivation has succeeded; before it, the
  // nearest existing folder on its path must be a writable directory. A probe file, not access(2):
  // access says yes to root on any directory, and only a real write sees a read-only mount or a
  // pseudo file system.
  std::string existing = out_dir;
  struct stat st{};
  while (stat(existing.c_str(), &st) != 0) {
    const size_t slash = existing.find_last_of('/', existing.size() > 1 ? existing.size() - 2 : 0);
    existing = slash == std::string::npos ? "." : slash == 0 ? "/" : existing.substr(0, slash);
  }
  if (!S_ISDIR(st.st_mode))
    throw InputError("--out: '" + existing + "' is not a directory" + (existing == out_dir ? "" : " (on the path of '" + out_dir + "')"));
  const std::string probe = existing + "/.ttgen_probe." + std::to_string(::getpid());
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
  if (fd < 0) throw InputError("--out: '" + existing + "' is not writable (" + std::strerror(errno) + ")");
  ::close(fd);
  ::unlink(probe.c_str());
  const Model model = load_model(f.model, f.variant, f.params);
  const RuleSet rules = parse_rule_set(f.rules);
  // The provenance names what was derived, defaults resolved.
  const std::string command = "ttgen derive --model " + f.model + " --variant " + model.variant + " --rules " +
                              f.rules + " --params " + model.parameter_set.name + (runtime ? " --runtime-params" : "") +
                              (language == Language::C ? " --language c" : "");
  start_progress(f);
  const Derivation d = derive(model, rules);
  const auto t0 = clock::now();
  EmitOptions opts{runtime, find_template_dir(template_dir), command, language};
  const EmitResult r = render(d, opts);
  progress::stop();
  create_directories(out_dir);
  // C: the source first, so a header never names a definition file that is not there.
  if (!r.source_name.empty()) write_atomically(out_dir + "/" + r.source_name, r.source_text);
  write_atomically(out_dir + "/" + r.file_name, r.text);
  const double emit_s = std::chrono::duration<double>(clock::now() - t0).count();

  std::printf("model        %s (variant %s, parameters %s)\n", f.model.c_str(), model.variant.c_str(),
              model.parameter_set.name.c_str());
  std::printf("coordinates  ");
  for (const auto& c : model.coordinates) std::printf("%s%s ", c.name.c_str(), c.fast ? "*" : "");
  std::printf("(%d; * = fast)\n", model.size());
  std::printf("rules        %s\n", rules.rules.empty() ? "none (exact)" : rules.name.c_str());
  for (const auto& info : all_rules())
    if (rules.has(info.rule)) std::printf("  %-28s eq. %s\n", info.name, info.cites);
  print_checks(d);
  std::printf("emitted      %s/%s", out_dir.c_str(), r.file_name.c_str());
  if (!r.source_name.empty()) std::printf(" + %s", r.source_name.c_str());
  std::printf("\n");
  for (const auto& fn : r.functions)
    std::printf("  %-20s %7ld ops (%ld add, %ld mul, %ld div), %d sin/cos, %d temporaries\n", fn.name.c_str(),
                fn.ops.total(), fn.ops.adds, fn.ops.muls, fn.ops.divs, fn.trig, fn.temporaries);
  std::printf("time         derive %.3f s, compile (expand, Horner, CSE) %.3f s, checks %.3f s, emit %.3f s, total %.3f s\n",
              d.derive_seconds, d.compile_seconds, d.check_seconds, emit_s,
              d.derive_seconds + d.compile_seconds + d.check_seconds + emit_s);
  return 0;
}

// The checks of the chosen variants x rule sets (default: every variant of the file; exact,
// thesis-ch3, thesis and each rule alone), as a markdown table.
int run_check_table(const std::string& model_file, std::vector<std::string> variants, std::vector<std::string> rule_sets,
                    const std::string& params) {
  const Model any = load_model(model_file, "", params);
  if (variants.empty()) variants = any.variant_names;
  if (rule_sets.empty()) {  // the rule sets that apply to the model
    rule_sets = {"exact"};
    if (rule_applies(Rule::SpinDominantPropeller, any)) {
      rule_sets.insert(rule_sets.end(), {"thesis-ch3", "thesis"});
      for (const auto& info : all_rules()) rule_sets.push_back(info.name);
    }
  }
  std::vector<std::pair<Model, RuleSet>> rows;  // everything validated before the first line is printed
  for (const auto& variant : variants) {
    const Model model = load_model(model_file, variant, params);
    for (const auto& rules : rule_sets) rows.emplace_back(model, parse_rule_set(rules));
  }
  std::printf("| variant | rules | M positive definite (min eigenvalue) | Mdot - 2C skew | residual (max sym part / max Mdot) | origin of the residual |\n");
  std::printf("|---|---|---|---|---|---|\n");
  for (const auto& [model, rules] : rows) {
    const Derivation d = derive(model, rules);
    const CheckReport& c = d.checks;
    const std::string origin =
        c.skew ? "-"
               : (c.residual_from_dropped_terms ? "terms dropped by gyro-dominant-coupling" : "unattributed") +
                     std::string("; largest at (") + c.skew_worst_entry + ")";
    std::printf("| %s | %s | %s (%.3e) | %s (%s) | %.1e | %s |\n", model.variant.c_str(), rules.name.c_str(),
                c.M_positive_definite ? "yes" : "NO", c.M_min_eigenvalue, c.skew ? "yes" : "no", c.skew_method.c_str(),
                c.skew_residual, origin.c_str());
    std::fflush(stdout);
  }
  return 0;
}

// eval's six outputs at many states from one derivation: JSON a line (each as the single-state
// output) or CSV (a header naming each entry by its coordinates, then a row a state).
class Evaluation {
 public:
  Evaluation(const Model& model, const Derivation& d) : model_(model), outputs_(equation_outputs(d)) {
    const std::map<std::string, int> slots = state_slots(model);
    for (size_t k = 0; k < outputs_.size(); ++k) programs_.emplace_back(d.compiled[k], slots);
  }

  // where: names the state in errors ("--q, --qd" or "--states FILE: line L").
  std::vector<std::vector<double>> values(const State& st, const std::string& where) const {
    const std::vector<double> in = state_array(model_, st);
    std::vector<std::vector<double>> all;
    for (size_t k = 0; k < outputs_.size(); ++k) {
      std::vector<double> v = evaluate_output(outputs_[k], programs_[k], in);
      for (double& x : v) x += 0.0;  // -0 (a product with a zero speed) prints as 0
      // JSON has no inf or NaN: a state whose result overflows double (a huge speed) is refused.
      for (size_t e = 0; e < v.size(); ++e)
        if (!std::isfinite(v[e]))
          throw InputError(where + ": " + key(k) + "[" + std::to_string(e) + "] (row-major) is " + json_number(v[e]) +
                           " at this state: expected values whose result is finite in double");
      all.push_back(std::move(v));
    }
    return all;
  }

  std::string json(const std::vector<std::vector<double>>& all) const {
    nlohmann::ordered_json js;
    js["coordinates"] = nlohmann::ordered_json::array();
    for (const auto& c : model_.coordinates) js["coordinates"].push_back(c.name);
    for (size_t k = 0; k < outputs_.size(); ++k) {
      const EquationOutputs& out = outputs_[k];
      const std::vector<double>& v = all[k];
      nlohmann::ordered_json value = nlohmann::ordered_json::array();
      for (int i = 0; i < out.rows; ++i) {
        if (out.cols == 1) value.push_back(v[i]);
        else value.push_back(std::vector<double>(v.begin() + i * out.cols, v.begin() + (i + 1) * out.cols));
      }
      js[key(k)] = value;
    }
    return js.dump();
  }

  std::string csv_header() const {
    std::string h;
    for (size_t k = 0; k < outputs_.size(); ++k)
      for (int i = 0; i < outputs_[k].rows; ++i)
        for (int j = 0; j < outputs_[k].cols; ++j)
          h += (h.empty() ? "" : ",") + key(k) + "_" + model_.coordinates[i].name +
               (outputs_[k].cols > 1 ? "_" + model_.coordinates[j].name : "");
    return h;
  }
  static std::string csv_row(const std::vector<std::vector<double>>& all) {
    std::string row;
    for (const auto& v : all)
      for (double x : v) row += (row.empty() ? "" : ",") + json_number(x);
    return row;
  }

 private:
  std::string key(size_t k) const {
    static const std::map<std::string, std::string> keys = {{"mass_matrix", "M"}, {"coriolis_matrix", "C"},
                                                            {"coriolis_times_qd", "Cqd"}, {"thrust", "f"},
                                                            {"drag", "d"}, {"gravity", "g"}};
    return keys.at(outputs_[k].name);
  }
  const Model& model_;
  std::vector<EquationOutputs> outputs_;
  std::vector<CompiledProgram> programs_;
};

int run_eval(const ModelFlags& f, const std::string& q_text, const std::string& qd_text, const std::string& states_path,
             const std::string& format) {
  if (format != "json" && format != "csv") throw InputError("--format: '" + format + "' is not a format (expected json or csv)");
  if (states_path.empty() && (q_text.empty() || qd_text.empty()))
    throw InputError("eval: give one state as --q and --qd, or many as --states FILE.csv");
  if (!states_path.empty() && (!q_text.empty() || !qd_text.empty()))
    throw InputError("--states: give either --states or --q and --qd, not both");
  const Model model = load_model(f.model, f.variant, f.params);
  const RuleSet rules = parse_rule_set(f.rules);
  const int n = model.size();
  std::vector<State> states;
  std::vector<std::string> where;
  if (states_path.empty()) {
    states.push_back({parse_list("--q", q_text, n, model), parse_list("--qd", qd_text, n, model)});
    where.push_back("--q, --qd");
  } else {
    for (auto& row : experiments::read_states_csv(states_path, "--states", model)) {
      states.push_back({std::move(row.q), std::move(row.qd)});
      where.push_back("--states " + states_path + ": state " + std::to_string(states.size()));
    }
  }
  start_progress(f);
  const Derivation d = derive(model, rules, /*run_checks=*/false);
  progress::stop();
  const Evaluation evaluation(model, d);
  // Every state evaluated before anything is printed: a bad state leaves stdout empty.
  std::vector<std::vector<std::vector<double>>> results;
  for (size_t s = 0; s < states.size(); ++s) results.push_back(evaluation.values(states[s], where[s]));
  std::string text;
  if (format == "csv") text = evaluation.csv_header() + "\n";
  for (const auto& r : results) text += (format == "csv" ? Evaluation::csv_row(r) : evaluation.json(r)) + "\n";
  std::cout << text << std::flush;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ttgen: equations of motion of the twist-tilt copter, derived symbolically and emitted as C++"};
  app.require_subcommand(1);
  ModelFlags f;
  std::string out_dir = "generated", template_dir, q_text, qd_text, language = "cpp";
  bool runtime = false, dry_run = false;

  CLI::App* derive_cmd = app.add_subcommand("derive", "derive, check and emit C++ into --out; print a summary");
  add_model_flags(derive_cmd, f);
  derive_cmd->add_option("--out", out_dir, "output directory")->capture_default_str();
  derive_cmd->add_flag("--runtime-params", runtime, "take parameters at run time (Params struct) instead of baking them in");
  derive_cmd->add_option("--templates", template_dir, "template directory (default: the source tree's templates/)");
  derive_cmd->add_option("--language", language, "cpp (NAME.hpp, templated on the scalar) or c (C99 NAME.h + NAME.c)")
      ->capture_default_str();
  derive_cmd->add_flag("--dry-run", dry_run,
                       "validate the input and print the paths derive would write, one a line; derive and write nothing "
                       "(--out need not exist yet)");

  CLI::App* eval_cmd =
      app.add_subcommand("eval", "evaluate M, C, Cqd, f, d, g at one state or at every state of a CSV; print JSON a line");
  add_model_flags(eval_cmd, f);
  std::string states_path, eval_format = "json";
  eval_cmd->add_option("--q", q_text, "coordinates, comma-separated, model order");
  eval_cmd->add_option("--qd", qd_text, "speeds, comma-separated, model order");
  eval_cmd->add_option("--states", states_path,
                       "CSV of states: columns q_<coordinate> and qd_<coordinate> (others, as compare's t, ignored)");
  eval_cmd->add_option("--format", eval_format, "json (an object a line) or csv")->capture_default_str();

  CLI::App* table_cmd = app.add_subcommand("checks", "print the checks of variants x rule sets as a markdown table");
  std::string table_model = "models/twist_tilt.yaml", table_params;
  std::vector<std::string> table_variants, table_rules;
  table_cmd->add_option("--model", table_model, "model file")->capture_default_str();
  table_cmd->add_option("--variant", table_variants, "variant (repeatable; default: every variant of the file)");
  table_cmd->add_option("--rules", table_rules,
                        "rule set (repeatable; default: exact, thesis-ch3, thesis and each rule alone)");
  table_cmd->add_option("--params", table_params, "parameter set (default: the file's default)");

  std::vector<experiments::Command> more = {experiments::add_mjcf_command(app), experiments::add_simulate_command(app),
                                           experiments::add_compare_command(app), experiments::add_cache_command(app)};

  app.set_version_flag("--version", kGeneratorVersion);  // the version the provenance header names

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are "errors" with exit code 0: CLI11 prints them. A real parse error
    // (unknown or repeated flag, missing value) is bad input like any other: exit 2.
    if (e.get_exit_code() == 0) return app.exit(e);
    std::fprintf(stderr, "ttgen: error: %s (see ttgen --help)\n", e.what());
    return 2;
  }
  try {
    if (*derive_cmd) return run_derive(f, out_dir, runtime, template_dir, language, dry_run);
    if (*eval_cmd) return run_eval(f, q_text, qd_text, states_path, eval_format);
    if (*table_cmd) return run_check_table(table_model, table_variants, table_rules, table_params);
    for (const auto& [cmd, run] : more)
      if (cmd && *cmd) return run();
  } catch (const InputError& e) {
    std::fprintf(stderr, "ttgen: error: %s\n", e.what());
    return 2;
  } catch (const progress::MemoryLimitError& e) {
    std::fprintf(stderr, "ttgen: error: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    // Not bad input but a bug: still a message and an exit code rather than an abort by signal.
    std::fprintf(stderr, "ttgen: internal error: %s\n", e.what());
    return 70;
  }
  return 1;
}
