#include "compiled_equations.hpp"

#include "derivation.hpp"
#include "emit.hpp"
#include "output_dir.hpp"
#include "progress.hpp"

#include <dlfcn.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

extern char** environ;

namespace ttgen::experiments {
namespace {

namespace fs = std::filesystem;
using namespace std::string_literals;

// The entry points' flags: those of the project's own release build, for a shared object.
const std::vector<std::string> kFlags = {"-std=c++17", "-O3", "-DNDEBUG", "-fPIC", "-shared"};

std::string compiler() {
  const char* cxx = std::getenv("CXX");
  return cxx && *cxx ? cxx : TTGEN_CXX_COMPILER;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs argv with stdout and stderr into `log`, returns its exit status; -1 with errno set when the
// program cannot be started. start() and finish() apart, so that several compilers run at once.
pid_t start(const std::vector<std::string>& argv, const std::string& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  const int err = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (err != 0) {
    errno = err;
    return -1;
  }
  return pid;
}
int finish(pid_t pid) {
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::string first_lines(const std::string& text, int lines) {
  std::istringstream in(text);
  std::string line, out;
  for (int k = 0; k < lines && std::getline(in, line); ++k) out += "\n  " + line;
  return out;
}

// The compiler's own identity (its --version's first line), once per process.
const std::string& compiler_identity() {
  static const std::string identity = [] {
    const std::string log = (fs::temp_directory_path() / ("ttgen-cxx-version." + std::to_string(::getpid()))).string();
    const pid_t pid = start({compiler(), "--version"}, log);
    if (pid < 0)
      throw InputError("cannot run the C++ compiler '" + compiler() + "' (" + std::strerror(errno) +
                       "): the run-time compiled equations need one; set $CXX to a C++17 compiler");
    const int status = finish(pid);
    const std::string text = read_text(log);
    std::error_code ec;
    fs::remove(log, ec);
    if (status != 0)
      throw InputError("the C++ compiler '" + compiler() + "' --version exited with status " + std::to_string(status) +
                       first_lines(text, 5));
    return text.substr(0, text.find('\n'));
  }();
  return identity;
}

// The program's own bytes: a rebuilt ttgen (another derivation, another emitter) never reads an
// entry an earlier build compiled.
const std::string& program_hash() {
  static const std::string hash = sha256_hex(read_text("/proc/self/exe"));
  return hash;
}

std::string key_of(const EquationsRequest& r) {
  std::ostringstream s;
  s << kGeneratorVersion << '\n' << program_hash() << '\n' << r.model->file_hash << '\n' << r.model->variant << '\n'
    << r.rules << '\n' << r.model->parameter_set.name << '\n' << (r.runtime_parameters ? "runtime" : "baked") << '\n'
    << compiler() << '\n' << compiler_identity() << '\n';
  for (const auto& f : kFlags) s << f << ' ';
  return sha256_hex(s.str()).substr(0, 32);
}

// The C entry points the loader looks up, around the header's Equations.
std::string entry_source(const std::string& header, const std::string& ns, const std::vector<std::string>& params) {
  std::ostringstream s;
  const bool runtime = !params.empty();
  s << "// Entry points of " << header << " for ttgen's run-time loader (experiments/compiled_equations.cpp).\n"
    << "#include \"" << header << "\"\n#include <cstddef>\n#include <cstring>\n\n"
    << "namespace gen = ttgen_generated::" << ns << ";\n";
  if (runtime) {
    s << "using Params = gen::Params<double>;\nstatic_assert(sizeof(Params) == " << params.size()
      << " * sizeof(double), \"the loader's parameter list is the header's\");\n";
    for (size_t k = 0; k < params.size(); ++k)
      s << "static_assert(offsetof(Params, " << params[k] << ") == " << k << " * sizeof(double), \"" << params[k]
        << "\");\n";
    s << "static Params params_of(const double* p) {\n  Params v;\n  std::memcpy(&v, p, sizeof v);\n  return v;\n}\n";
  }
  const std::string P = runtime ? "params_of(p), " : "";
  s << "\nextern \"C\" {\nextern const int ttgen_size = gen::kSize;\n";
  for (const char* f : {"mass_matrix", "coriolis_times_qd", "thrust", "drag", "gravity"})
    s << "void ttgen_" << f << "(const double* p, const double* q, const double* qd, double* out) {\n  (void)p;\n"
      << "  gen::Equations::" << f << "(q, qd, " << P << "out);\n}\n";
  s << "}\n";
  return s.str();
}

template <class F>
F symbol(void* handle, const char* name, const std::string& library) {
  void* f = ::dlsym(handle, name);
  if (!f) throw InputError(library + ": no symbol " + name + " (a stale cache entry? ttgen cache clear)");
  return reinterpret_cast<F>(f);
}

std::shared_ptr<CompiledEquations> open(const std::string& library, const std::string& name,
                                        const EquationsRequest& r, bool compiled_now) {
  auto e = std::make_shared<CompiledEquations>();
  e->handle = ::dlopen(library.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!e->handle) throw InputError(library + ": cannot load (" + std::string(::dlerror()) + "); ttgen cache clear");
  e->library = library;
  e->name = name;
  e->compiled_now = compiled_now;
  e->size = *symbol<const int*>(e->handle, "ttgen_size", library);
  using O = CompiledEquations::Outputs;
  e->mass_matrix = symbol<O>(e->handle, "ttgen_mass_matrix", library);
  e->coriolis_times_qd = symbol<O>(e->handle, "ttgen_coriolis_times_qd", library);
  e->thrust = symbol<O>(e->handle, "ttgen_thrust", library);
  e->drag = symbol<O>(e->handle, "ttgen_drag", library);
  e->gravity = symbol<O>(e->handle, "ttgen_gravity", library);
  if (r.runtime_parameters) {
    e->parameter_names = r.model->free_parameters();
    for (const auto& p : e->parameter_names) e->parameter_values.push_back(r.model->parameter_set.values.at(p));
  }
  if (e->size != r.model->size())
    throw InputError(library + ": " + std::to_string(e->size) + " coordinates, the model " +
                     std::to_string(r.model->size()) + " (a stale cache entry? ttgen cache clear)");
  return e;
}

std::string describe(const EquationsRequest& r) {
  return r.model->file + " variant " + r.model->variant + ", rules " + r.rules + ", parameters " +
         r.model->parameter_set.name + (r.runtime_parameters ? " (run-time values)" : "");
}

}  // namespace

CompiledEquations::~CompiledEquations() {
  if (handle) ::dlclose(handle);
}

std::string cache_dir() {
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  if (xdg && *xdg == '/') return std::string(xdg) + "/ttgen";
  const char* home = std::getenv("HOME");
  if (home && *home) return std::string(home) + "/.cache/ttgen";
  throw InputError("neither $XDG_CACHE_HOME nor $HOME is set: no folder for the compiled equations' cache");
}

std::vector<std::shared_ptr<const CompiledEquations>> load_compiled_equations(const std::vector<EquationsRequest>& requests) {
  const std::string dir = cache_dir();
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir, ec))
    throw InputError("cannot create the cache folder " + dir + " (" + (ec ? ec.message() : "not a folder") +
                     "; set XDG_CACHE_HOME to another folder)");
  std::vector<std::string> keys;
  std::map<std::string, size_t> missing;  // key -> first request with it
  for (size_t k = 0; k < requests.size(); ++k) {
    keys.push_back(key_of(requests[k]));
    if (!fs::exists(dir + "/" + keys[k] + ".so") && !missing.count(keys[k])) missing[keys[k]] = k;
  }
  std::map<std::string, std::string> names;
  for (size_t k = 0; k < requests.size(); ++k)
    names[keys[k]] = generated_name(*requests[k].model, parse_rule_set(requests[k].rules), requests[k].runtime_parameters);

  if (!missing.empty()) {
    // The entries are built here and renamed into place together.
    std::unique_ptr<OutputDir> build;
    try {
      build = std::make_unique<OutputDir>(dir);
    } catch (const InputError&) {
      throw InputError("the cache folder " + dir + " is not writable (set XDG_CACHE_HOME to another folder)");
    }
    OutputDir& staging = *build;
    struct Build {
      std::string key, log, what;
      pid_t pid;
    };
    std::vector<Build> builds;
    const auto t0 = std::chrono::steady_clock::now();
    // Derived one after another (GiNaC is not thread-safe), compiled side by side.
    for (const auto& [key, k] : missing) {
      const EquationsRequest& r = requests[k];
      std::fprintf(stderr, "ttgen: compiling the equations of %s for run time (cached in %s)\n", describe(r).c_str(),
                   dir.c_str());
      progress::stage("deriving " + names[key] + " for run time");
      const RuleSet rules = parse_rule_set(r.rules);
      const Derivation d = derive(*r.model, rules, false);
      const std::string command = "ttgen derive --model " + r.model->file + " --variant " + r.model->variant +
                                  " --rules " + r.rules + " --params " + r.model->parameter_set.name +
                                  (r.runtime_parameters ? " --runtime-params" : "");
      const EmitResult header = render(d, {r.runtime_parameters, find_template_dir(), command, Language::Cpp});
      const std::string entry = key + ".cpp";
      std::ofstream(staging.staged(header.file_name)) << header.text;
      std::ofstream(staging.staged(entry))
          << entry_source(header.file_name, names[key], r.runtime_parameters ? r.model->free_parameters() : std::vector<std::string>{});
      std::vector<std::string> argv = {compiler()};
      argv.insert(argv.end(), kFlags.begin(), kFlags.end());
      for (const std::string& a : {"-I" + staging.staging(), staging.staged(entry), "-o"s, staging.staged(key + ".so")})
        argv.push_back(a);
      const std::string log = staging.staged(key + ".log");
      const pid_t pid = start(argv, log);
      if (pid < 0)
        throw InputError("cannot run the C++ compiler '" + compiler() + "' (" + std::strerror(errno) +
                         "): the run-time compiled equations need one; set $CXX to a C++17 compiler");
      builds.push_back({key, log, describe(r), pid});
    }
    progress::stage("compiling " + std::to_string(builds.size()) + " shared object(s) with " + compiler());
    std::string failure;
    for (const Build& b : builds) {
      const int status = finish(b.pid);
      if (status != 0 && failure.empty())
        failure = "compiling the equations of " + b.what + " failed: " + compiler() + " exited with status " +
                  std::to_string(status) + first_lines(read_text(b.log), 10);
    }
    if (!failure.empty()) throw InputError(failure);  // `staging` removes every file of the build
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    char when[32];
    const std::time_t now = std::time(nullptr);
    std::strftime(when, sizeof when, "%Y-%m-%d %H:%M:%S", std::localtime(&now));
    for (const Build& b : builds) {
      std::ofstream(staging.staged(b.key + ".txt")) << b.what << ", " << names[b.key] << ", compiled " << when << " in "
                                                    << std::lround(seconds * 10) / 10.0 << " s\n";
      for (const std::string& ext : {".cpp"s, ".log"s}) fs::remove(staging.staged(b.key + ext));
    }
    for (const auto& [key, k] : missing) fs::remove(staging.staged(names[key] + ".hpp"), ec);
    staging.commit([](const std::string&) { return false; });  // rename(2) each into place
  }
  std::vector<std::shared_ptr<const CompiledEquations>> out;
  std::map<std::string, std::shared_ptr<const CompiledEquations>> loaded;
  for (size_t k = 0; k < requests.size(); ++k) {
    auto& e = loaded[keys[k]];
    if (!e) e = open(dir + "/" + keys[k] + ".so", names[keys[k]], requests[k], missing.count(keys[k]) > 0);
    out.push_back(e);
  }
  return out;
}

std::vector<CacheEntry> cache_entries() {
  std::vector<CacheEntry> out;
  std::error_code ec;
  const std::string dir = cache_dir();
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().extension() != ".so") continue;
    CacheEntry c;
    c.key = e.path().stem().string();
    c.bytes = static_cast<long long>(fs::file_size(e.path(), ec));
    std::string text = read_text((e.path().parent_path() / (c.key + ".txt")).string());
    c.description = text.substr(0, text.find('\n'));
    out.push_back(c);
  }
  std::sort(out.begin(), out.end(), [](const CacheEntry& a, const CacheEntry& b) { return a.description < b.description; });
  return out;
}

int clear_cache() {
  std::error_code ec;
  const std::string dir = cache_dir();
  int removed = 0;
  if (!fs::is_directory(dir, ec)) return 0;
  std::vector<fs::path> doomed;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    // Entries, and the build folders of processes killed outright (SIGKILL: no handler ran) an
    // hour ago or more (a younger one may be a build under way).
    const bool stale_build = name.rfind(".ttgen-", 0) == 0 &&
                             fs::last_write_time(e.path(), ec) < fs::file_time_type::clock::now() - std::chrono::hours(1);
    if (e.path().extension() == ".so") ++removed;
    if (e.path().extension() == ".so" || e.path().extension() == ".txt" || stale_build) doomed.push_back(e.path());
  }
  for (const auto& p : doomed) fs::remove_all(p, ec);
  return removed;
}

}  // namespace ttgen::experiments
