#include "output_dir.hpp"

#include "model.hpp"

#include <fcntl.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <set>
#include <system_error>

namespace ttgen::experiments {

namespace fs = std::filesystem;

namespace {

// The folders an interruption must remove: fixed storage, so that the signal handler needs no
// allocation; it uses only system calls (open, getdents64, unlinkat, rmdir, _exit).
constexpr int kMaxFolders = 8;
struct Folder {
  char staging[4096];
  char created[4096];  // `dir`, if this command created it; else empty
  volatile sig_atomic_t active;
};
Folder folders[kMaxFolders];

void remove_flat_folder(const char* path) {
  const int fd = ::open(path, O_RDONLY | O_DIRECTORY);
  if (fd >= 0) {
    alignas(8) static char buffer[8192];
    for (;;) {
      const long n = ::syscall(SYS_getdents64, fd, buffer, sizeof buffer);
      if (n <= 0) break;
      for (long at = 0; at < n;) {
        // struct linux_dirent64: ino (8), off (8), reclen (2), type (1), name.
        unsigned short reclen;
        std::memcpy(&reclen, buffer + at + 16, sizeof reclen);
        const char* name = buffer + at + 19;
        if (std::strcmp(name, ".") != 0 && std::strcmp(name, "..") != 0) ::unlinkat(fd, name, 0);
        at += reclen;
      }
    }
    ::close(fd);
  }
  ::rmdir(path);
}

extern "C" void on_interrupt(int sig) {
  for (Folder& f : folders) {
    if (!f.active) continue;
    remove_flat_folder(f.staging);
    if (f.created[0]) ::rmdir(f.created);  // only if empty
  }
  ::_exit(128 + sig);
}

int register_folder(const std::string& staging, const std::string& created) {
  static bool installed = false;
  if (!installed) {
    struct sigaction action {};
    action.sa_handler = on_interrupt;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, nullptr);
    sigaction(SIGTERM, &action, nullptr);
    installed = true;
  }
  for (int k = 0; k < kMaxFolders; ++k) {
    if (folders[k].active) continue;
    std::snprintf(folders[k].staging, sizeof folders[k].staging, "%s", staging.c_str());
    std::snprintf(folders[k].created, sizeof folders[k].created, "%s", created.c_str());
    folders[k].active = 1;
    return k;
  }
  return -1;  // more folders than slots: an interruption leaves this one (never the case: one a command)
}

void unregister_folder(int k) {
  if (k >= 0) folders[k].active = 0;
}

}  // namespace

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
  slot_ = register_folder(staging_, created_dir_ ? dir_ : "");
}

OutputDir::~OutputDir() {
  unregister_folder(slot_);
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
  if (created_dir_) fs::remove(dir_, ec);  // only if still empty
}

void OutputDir::commit(const std::function<bool(const std::string&)>& owned) {
  // From here the files move into dir(): an interruption must not remove what is half moved, so
  // it waits until the move is done (blocked, then delivered: the handler finds nothing to do).
  sigset_t block, previous;
  sigemptyset(&block);
  sigaddset(&block, SIGINT);
  sigaddset(&block, SIGTERM);
  sigprocmask(SIG_BLOCK, &block, &previous);
  unregister_folder(slot_);
  slot_ = -1;
  std::set<std::string> written;
  for (const auto& e : fs::directory_iterator(staging_)) written.insert(e.path().filename().string());
  for (const auto& e : fs::directory_iterator(dir_)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && owned(name) && !written.count(name)) fs::remove(e.path());
  }
  for (const auto& name : written) fs::rename(staged(name), final_path(name));  // same file system
  fs::remove(staging_);
  committed_ = true;
  sigprocmask(SIG_SETMASK, &previous, nullptr);
}

}  // namespace ttgen::experiments
