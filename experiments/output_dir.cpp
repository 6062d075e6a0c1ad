#include "output_dir.hpp"

#include "model.hpp"

#include <cstdlib>
#include <filesystem>
#include <set>
#include <system_error>

namespace ttgen::experiments {

namespace fs = std::filesystem;

OutputDir::OutputDir(std::string dir) : dir_(std::move(dir)) {
  std::error_code ec;
  if (fs::exists(dir_, ec) && !fs::is_directory(dir_, ec))
    throw InputError("--out: '" + dir_ + "' exists and is not a directory");
  if (!fs::exists(dir_, ec)) {
    fs::create_directories(dir_, ec);
    if (ec) throw InputError("--out: cannot create directory '" + dir_ + "' (" + ec.message() + ")");
    created_dir_ = true;
  }
  std::string pattern = dir_ + "/.ttgen-XXXXXX";
  if (!::mkdtemp(pattern.data())) {
    if (created_dir_) fs::remove(dir_, ec);
    throw InputError("--out: '" + dir_ + "' is not writable");
  }
  staging_ = pattern;
}

OutputDir::~OutputDir() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
  if (created_dir_) fs::remove(dir_, ec);  // only if still empty
}

void OutputDir::commit(const std::function<bool(const std::string&)>& owned) {
  std::set<std::string> written;
  for (const auto& e : fs::directory_iterator(staging_)) written.insert(e.path().filename().string());
  for (const auto& e : fs::directory_iterator(dir_)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && owned(name) && !written.count(name)) fs::remove(e.path());
  }
  for (const auto& name : written) fs::rename(staged(name), final_path(name));  // same file system
  fs::remove(staging_);
  committed_ = true;
}

}  // namespace ttgen::experiments
