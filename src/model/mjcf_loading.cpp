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

namespace {

// mjVFS is 2 MB of fixed arrays, cleared by mj_defaultVFS: one per thread, emptied after every load.
mjVFS& stagingVfs() {
  thread_local const std::unique_ptr<mjVFS> vfs = [] {
    std::unique_ptr<mjVFS> v(new mjVFS);
    mj_defaultVFS(v.get());
    return v;
  }();
  return *vfs;
}

}  // namespace

MjModelPtr loadMjcfText(const std::string& name, const std::string& xml, std::string& error) {
  mjVFS* vfs = &stagingVfs();
  if (mj_makeEmptyFileVFS(vfs, name.c_str(), static_cast<int>(xml.size())) != 0) {
    error = "cannot stage the model text for MuJoCo";
    return nullptr;
  }
  const int file = mj_findFileVFS(vfs, name.c_str());
  std::copy(xml.begin(), xml.end(), static_cast<char*>(vfs->filedata[file]));
  std::array<char, 1024> buffer{};
  MjModelPtr model(mj_loadXML(name.c_str(), vfs, buffer.data(), static_cast<int>(buffer.size())));
  mj_deleteFileVFS(vfs, name.c_str());
  if (!model) error = buffer.data();
  return model;
}

std::string withKinematicsSizes(const std::string& xml) {
  const std::size_t root = xml.find("<mujoco");
  const std::size_t end = root == std::string::npos ? root : xml.find('>', root);
  if (end == std::string::npos || xml[end - 1] == '/') return xml;  // not an MJCF the compiler accepts anyway
  constexpr int kStack = 1000 + 100 * kMaxArmDof * kMaxArmDof;  // mjtNums: 123 KB
  return xml.substr(0, end + 1) + "<size njmax=\"10\" nconmax=\"10\" nstack=\"" + std::to_string(kStack) +
         "\"/>" + xml.substr(end + 1);
}

}  // namespace coopmanip::model::detail
