#pragma once

// The file a fuzz target writes each input to, so that the code under test reads it as the command does:
// <tmp>/coopmanip_fuzz_<target>_<pid>/<folder>/input.yaml, beside links to the source's folders an input may
// name by relative path (../models/puma560_gripper.xml, as the shipped files do). The folder and its links
// (not what they point to) are removed when the fuzzer exits.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <string>
#include <system_error>

namespace coopmanip::fuzz {

class InputFile {
 public:
  InputFile(const std::string& target, const std::string& folder, std::initializer_list<const char*> links)
      : dir_(std::filesystem::temp_directory_path() /
             ("coopmanip_fuzz_" + target + "_" + std::to_string(getpid()))),
        path_((dir_ / folder / "input.yaml").string()) {
    std::filesystem::create_directories(dir_ / folder);
    std::error_code ec;
    for (const char* linked : links)
      std::filesystem::create_directory_symlink(std::filesystem::path(COOPMANIP_SOURCE_DIR) / linked,
                                                dir_ / linked, ec);
  }
  ~InputFile() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  const std::string& path() const { return path_; }
  void write(const std::uint8_t* data, std::size_t size) const {
    std::ofstream out(path_, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }

 private:
  std::filesystem::path dir_;
  std::string path_;
};

}  // namespace coopmanip::fuzz
