#include "model/mjcf_loading.hpp"

#include <algorithm>
#include <array>
#include <fstream>
#include <memory>
#include <sstream>

namespace coopmanip::model::detail {

std::optional<std::string> readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

MjModelPtr loadMjcfText(const std::string& name, const std::string& xml, std::string& error) {
  auto vfs = std::make_unique<mjVFS>();  // large (fixed arrays): on the heap
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), name.c_str(), static_cast<int>(xml.size())) != 0) {
    error = "cannot stage the model text for MuJoCo";
    return nullptr;
  }
  const int file = mj_findFileVFS(vfs.get(), name.c_str());
  std::copy(xml.begin(), xml.end(), static_cast<char*>(vfs->filedata[file]));
  std::array<char, 1024> buffer{};
  MjModelPtr model(mj_loadXML(name.c_str(), vfs.get(), buffer.data(), static_cast<int>(buffer.size())));
  mj_deleteVFS(vfs.get());
  if (!model) error = buffer.data();
  return model;
}

}  // namespace coopmanip::model::detail
