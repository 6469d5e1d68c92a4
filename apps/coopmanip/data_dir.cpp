#include "data_dir.hpp"

#include <cstdlib>
#include <filesystem>

namespace coopmanip::app {

std::string dataDir() {
  namespace fs = std::filesystem;
  if (const char* env = std::getenv("COOPMANIP_DATA_DIR"); env && *env) return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "coopmanip";
    if (fs::is_directory(installed / "models", ec)) return installed.string();
  }
  return COOPMANIP_SOURCE_DIR;
}

std::string webDir() {
  namespace fs = std::filesystem;
  if (const char* env = std::getenv("COOPMANIP_WEB_DIR"); env && *env) return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "coopmanip" / "web";
    if (fs::is_regular_file(installed / "index.html", ec)) return installed.string();
  }
  return COOPMANIP_WEB_BUILD_DIR;
}

}  // namespace coopmanip::app
