#pragma once
// Atomic output: every file is written to a temporary name in its destination folder and renamed
// into place only when complete, so a failure never leaves a half-written output.

#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <string>
#include <system_error>

#include "travex/core/Error.hpp"

namespace travex {

namespace fs = std::filesystem;

/// Writes `target` atomically. `writer` receives a temporary path in the same folder with the
/// same extension (so writers that choose a format by extension, like cv::imwrite or GDAL, work)
/// and must create that file; on success it is renamed to `target`, on any exception it is removed.
/// @throws InvalidInput when the folder cannot be created or the rename fails.
inline void writeAtomically(const fs::path& target,
                            const std::function<void(const fs::path& tmp)>& writer) {
  std::error_code ec;
  if (target.has_parent_path()) fs::create_directories(target.parent_path(), ec);
  if (ec)
    throw InvalidInput(target.parent_path().string() + ": cannot create folder: " + ec.message());
  static thread_local std::mt19937_64 gen{std::random_device{}()};
  const fs::path tmp =
      target.parent_path() / ("." + target.stem().string() + ".tmp" +
                              std::to_string(gen() % 1000000) + target.extension().string());
  try {
    writer(tmp);
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  std::error_code rename_ec;
  fs::rename(tmp, target, rename_ec);
  if (rename_ec) {
    fs::remove(tmp, ec);  // its own code, so the message keeps the rename's reason
    throw InvalidInput(target.string() + ": cannot write: " + rename_ec.message());
  }
}

/// Writes text (or bytes) to `target` atomically.
inline void writeTextAtomically(const fs::path& target, const std::string& content) {
  writeAtomically(target, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw InvalidInput(target.string() + ": cannot open for writing");
    out << content;
    out.close();
    if (!out) throw InvalidInput(target.string() + ": write failed");
  });
}

}  // namespace travex
