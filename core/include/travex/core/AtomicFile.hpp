#pragma once
// Atomic output: every file is written to a temporary name in its destination folder and renamed
// into place only when complete, so a failure never leaves a half-written output. The temporary
// names of writes in progress are registered, so that a signal handler can remove them
// (removeTemporaryFilesForSignal) before the process dies.

#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <ostream>
#include <random>
#include <string>
#include <system_error>

#include "travex/core/Error.hpp"

namespace travex {

namespace fs = std::filesystem;

namespace detail {

/// One registered temporary file, read by a signal handler as a sequence lock: the owner makes
/// `seq` odd while it writes `path` (atomic characters, so a concurrent read is no data race)
/// and even when done, then sets `ready`; the handler copies the path and uses the copy only if
/// `seq` was even and unchanged and `ready` held throughout.
inline constexpr std::size_t kTemporaryPathBytes = 4096;
struct TemporaryFileSlot {
  std::atomic<bool> claimed{false};
  std::atomic<bool> ready{false};
  std::atomic<unsigned> seq{0};
  std::array<std::atomic<char>, kTemporaryPathBytes> path{};
};
inline constexpr std::size_t kTemporaryFileSlots = 64;
inline std::array<TemporaryFileSlot, kTemporaryFileSlots> g_temporary_files{};

}  // namespace detail

/// Registers a temporary file for removal by removeTemporaryFilesForSignal() while alive. A path
/// too long for a slot, or more than 64 at once (threads writing in parallel), is not
/// registered: its removal on a signal is best effort.
class TemporaryFileGuard {
 public:
  explicit TemporaryFileGuard(const fs::path& path) {
    const std::string s = path.string();
    if (s.size() + 1 > detail::kTemporaryPathBytes) return;
    for (std::size_t i = 0; i < detail::kTemporaryFileSlots; ++i) {
      auto& slot = detail::g_temporary_files[i];
      bool expected = false;
      if (!slot.claimed.compare_exchange_strong(expected, true)) continue;
      slot.seq.fetch_add(1);  // odd: being written
      for (std::size_t k = 0; k <= s.size(); ++k)
        slot.path[k].store(s.c_str()[k], std::memory_order_relaxed);
      slot.seq.fetch_add(1);  // even: complete
      slot.ready.store(true);
      slot_ = static_cast<int>(i);
      return;
    }
  }
  ~TemporaryFileGuard() {
    if (slot_ < 0) return;
    auto& slot = detail::g_temporary_files[static_cast<std::size_t>(slot_)];
    slot.ready.store(false);
    slot.claimed.store(false);
  }
  TemporaryFileGuard(const TemporaryFileGuard&) = delete;
  TemporaryFileGuard& operator=(const TemporaryFileGuard&) = delete;

 private:
  int slot_ = -1;
};

/// Removes every registered temporary file. Async-signal-safe (atomic loads and unlink only):
/// for a SIGINT/SIGTERM handler that then lets the signal end the process.
inline void removeTemporaryFilesForSignal() noexcept {
  char copy[detail::kTemporaryPathBytes];
  for (auto& slot : detail::g_temporary_files) {
    if (!slot.ready.load()) continue;
    const unsigned before = slot.seq.load();
    if (before % 2 != 0) continue;
    std::size_t k = 0;
    for (; k + 1 < detail::kTemporaryPathBytes; ++k)
      if ((copy[k] = slot.path[k].load(std::memory_order_relaxed)) == '\0') break;
    copy[k] = '\0';
    if (slot.seq.load() == before && slot.ready.load()) ::unlink(copy);
  }
}

/// Writes `target` atomically. `writer` receives a temporary path in the same folder with the
/// same extension (so writers that choose a format by extension, like GDAL, work) and must
/// create that file; on success it is renamed to `target`, on any exception it is removed.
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
  const TemporaryFileGuard guard(tmp);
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

/// Writes `target` atomically through a stream: `writer` fills it, then the file is closed and
/// checked, so a full disk or a file-size limit (whose errors a stream reports only on its
/// final flush) is an error naming `target` and the system's reason, never a truncated file.
/// @throws InvalidInput as writeAtomically, and when the stream fails.
inline void writeStreamAtomically(const fs::path& target,
                                  const std::function<void(std::ostream& out)>& writer) {
  writeAtomically(target, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out)
      throw InvalidInput(target.string() + ": cannot open for writing: " + std::strerror(errno));
    errno = 0;
    writer(out);
    out.flush();
    const int flush_errno = errno;
    out.close();
    if (!out) {
      const int e = errno != 0 ? errno : flush_errno;
      throw InvalidInput(target.string() + ": write failed" +
                         (e != 0 ? std::string(": ") + std::strerror(e) : std::string()));
    }
  });
}

/// Writes text (or bytes) to `target` atomically.
inline void writeTextAtomically(const fs::path& target, const std::string& content) {
  writeStreamAtomically(target, [&](std::ostream& out) {
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
  });
}

}  // namespace travex
