#pragma once

// The HDF5 format of a run's log (run_log.hpp): one table, /log, a compound dataset of one field per column.

#include <memory>
#include <string>

#include "io/run_log.hpp"

namespace coopmanip::io {

std::unique_ptr<LogFile> openHdf5LogFile(const std::string& path, const SignalSchema& schema,
                                         const LogContext& context);
/// Whether the file starts with HDF5's signature.
bool isHdf5File(const std::string& path);
LogTable readHdf5Log(const std::string& path);

}  // namespace coopmanip::io
