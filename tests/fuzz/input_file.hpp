#pragma once

// The file a fuzz target writes each input to, so that the code under test reads it as the command does:
// <folder>/input.yaml in the process's scratch folder (tests/support/scratch.hpp: removed, with the links,
// not what they point to, when the fuzzer exits), beside links to the source's folders an input may name by
// relative path (../models/puma560_gripper.xml, as the shipped files do).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <string>
#include <system_error>

#include "../support/scratch.hpp"

namespace coopmanip::fuzz {

class InputFile {
 public:
  InputFile(const std::string& folder, std::initializer_list<const char*> links)
      : path_((test::scratchRoot() / folder / "input.yaml").string()) {
    std::filesystem::create_directories(test::scratchRoot() / folder);
    std::error_code ec;
    for (const char* linked : links)
      std::filesystem::create_directory_symlink(std::filesystem::path(COOPMANIP_SOURCE_DIR) / linked,
                                                test::scratchRoot() / linked, ec);
  }

  const std::string& path() const { return path_; }
  void write(const std::uint8_t* data, std::size_t size) const {
    std::ofstream out(path_, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }

 private:
  std::string path_;
};

}  // namespace coopmanip::fuzz
