#pragma once
// The built-in readers behind openCloud() (src/CloudSource.cpp registers them). Private to
// perception: callers go through openCloud() so that every source is validated the same way.

#include <filesystem>
#include <memory>

#include "travex/perception/CloudSource.hpp"

namespace travex::perception::detail {

/// PCD through PCL (ASCII, binary, binary_compressed; any mix of F/U/I fields). src/PclIo.cpp.
std::unique_ptr<CloudSource> openPcd(const std::filesystem::path& path);
/// PLY through PCL (ASCII and binary vertex elements). src/PclIo.cpp.
std::unique_ptr<CloudSource> openPly(const std::filesystem::path& path);
/// Leica PTX, ASCII, several scans per file. src/PtxReader.cpp.
std::unique_ptr<CloudSource> openPtx(const std::filesystem::path& path);

}  // namespace travex::perception::detail
