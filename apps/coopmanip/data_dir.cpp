#include "data_dir.hpp"

#include <cstdlib>
#include <filesystem>

namespace coopmanip::app {

namespace {

namespace fs = std::filesystem;

// $env if set; else <prefix>/share/coopmanip/<sub> next to an installed binary, if `marker` is in it; else
// `fallback` (the source or build tree this binary was built from).
std::string locate(const char* env_name, const fs::path& sub, const char* marker, const char* fallback) {
  if (const char* env = std::getenv(env_name); env && *env) return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "coopmanip" / sub;
    if (fs::exists(installed / marker, ec)) return installed.lexically_normal().string();
  }
  return fallback;
}

}  // namespace

std::string dataDir() { return locate("COOPMANIP_DATA_DIR", "", "models", COOPMANIP_SOURCE_DIR); }

std::string webDir() { return locate("COOPMANIP_WEB_DIR", "web", "index.html", COOPMANIP_WEB_BUILD_DIR); }

}  // namespace coopmanip::app
