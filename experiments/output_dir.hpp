// All-or-nothing output of a command into a directory (--out). The directory is checked before
// any computation; files are written into a fresh temporary folder inside it and moved in only
// when the command has succeeded, replacing the command's own files of an earlier run (none is
// left stale beside the new ones). A command that fails leaves the directory as it was; so does
// one interrupted by SIGINT or SIGTERM: the signal removes the temporary folder (and `dir` if the
// command created it) and ends the process with exit code 130 or 143.
#pragma once

#include <functional>
#include <string>

namespace ttgen::experiments {

class OutputDir {
 public:
  // Creates `dir` if needed and a temporary folder in it; throws InputError naming --out if
  // `dir` is not a directory or cannot be written.
  explicit OutputDir(std::string dir);
  ~OutputDir();  // without commit(): removes the temporary folder (and `dir` if it created it)
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  const std::string& dir() const { return dir_; }
  const std::string& staging() const { return staging_; }
  std::string staged(const std::string& file) const { return staging_ + "/" + file; }  // write here
  std::string final_path(const std::string& file) const { return dir_ + "/" + file; }   // report this

  // Moves every staged file into dir(); first removes the files of dir() that `owned` claims for
  // this command and that this run did not write.
  void commit(const std::function<bool(const std::string&)>& owned);

 private:
  std::string dir_, staging_;
  bool created_dir_ = false, committed_ = false;
  int slot_ = -1;  // its entry among the folders an interruption removes
};

}  // namespace ttgen::experiments
