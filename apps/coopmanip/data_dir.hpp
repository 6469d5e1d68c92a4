#pragma once

#include <string>

namespace coopmanip::app {

/// Where models/ and scenarios/ are: $COOPMANIP_DATA_DIR if set, else <prefix>/share/coopmanip next to an
/// installed binary, else the source tree the binary was built from.
std::string dataDir();

}  // namespace coopmanip::app
