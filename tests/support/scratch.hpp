#pragma once

// Scratch space for a test process: one folder under the system's temporary folder, named with the process
// id, removed with everything in it when the process ends. A suite run leaves nothing behind (before, every
// test process left its folders: 2.7 GB in /tmp here after a few weeks of runs).

#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace coopmanip::test {

class ScratchRoot {
 public:
  ScratchRoot()
      : owner_(getpid()),
        path_(std::filesystem::temp_directory_path() / ("coopmanip_test_" + std::to_string(owner_))) {
    std::filesystem::create_directories(path_);
  }
  ~ScratchRoot() {
    if (getpid() != owner_) return;  // a forked child that exits normally leaves its parent's files alone
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchRoot(const ScratchRoot&) = delete;
  ScratchRoot& operator=(const ScratchRoot&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  pid_t owner_;
  std::filesystem::path path_;
};

/// This process's scratch folder, made on first use.
inline const std::filesystem::path& scratchRoot() {
  static const ScratchRoot root;
  return root.path();
}

/// <scratch>/<group>/<name>, emptied; made when `make` (else only its parent, for commands that make it).
inline std::string freshDir(const std::string& group, const std::string& name, bool make) {
  const std::filesystem::path dir = scratchRoot() / group / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(make ? dir : dir.parent_path());
  return dir.string();
}

}  // namespace coopmanip::test
