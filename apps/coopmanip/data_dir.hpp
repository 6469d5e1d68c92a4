#pragma once

#include <string>

namespace coopmanip::app {

/// Where models/ and scenarios/ are: $COOPMANIP_DATA_DIR if set, else <prefix>/share/coopmanip next to an
/// installed binary, else the source tree the binary was built from.
std::string dataDir();

/// Where the built live page is: $COOPMANIP_WEB_DIR if set, else <prefix>/share/coopmanip/web next to an
/// installed binary, else the build tree's web/.
std::string webDir();

}  // namespace coopmanip::app
