// Runs the refshape binary as a user would and captures its exit code, stdout and stderr.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace refshape::testing {

struct CliResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

// Runs REFSHAPE_BINARY with `args` (each passed as one argument, shell-quoted).
CliResult RunRefshape(const std::vector<std::string>& args);

// A fresh, empty scratch folder for one test; removed by the destructor.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& name);
  ~ScratchDir();
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }
  void Write(const std::string& name, const std::string& content) const;
  std::string Read(const std::string& name) const;
  // Every file name in the folder, sorted (to prove nothing half-written is left).
  std::vector<std::string> Files() const;

 private:
  std::filesystem::path path_;
};

}  // namespace refshape::testing
