// writeAtomically / writeTextAtomically: a complete file or none, and the reason on failure.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "FileSizeLimit.hpp"
#include "travex/core/AtomicFile.hpp"

namespace fs = std::filesystem;

namespace {

fs::path freshFolder(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("travex-atomic-" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::size_t entries(const fs::path& d) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(d)) ++n;
  return n;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST(AtomicFile, WritesTheWholeFileAndLeavesNoTemporary) {
  const fs::path d = freshFolder("ok");
  travex::writeTextAtomically(d / "sub" / "a.json", "{\"x\": 1}\n");
  EXPECT_EQ(slurp(d / "sub" / "a.json"), "{\"x\": 1}\n");
  EXPECT_EQ(entries(d / "sub"), 1u);
  fs::remove_all(d);
}

TEST(AtomicFile, AFailingWriterLeavesNeitherTargetNorTemporary) {
  const fs::path d = freshFolder("throw");
  EXPECT_THROW(travex::writeAtomically(d / "b.png",
                                       [](const fs::path& tmp) {
                                         std::ofstream(tmp) << "half";
                                         throw std::runtime_error("encoder failed");
                                       }),
               std::runtime_error);
  EXPECT_EQ(entries(d), 0u);
  fs::remove_all(d);
}

TEST(AtomicFile, AFailedRenameNamesItsReason) {
  // A non-empty folder in the target's place: the rename fails (EISDIR or ENOTEMPTY), and the
  // message must carry that reason, not the success of removing the temporary afterwards.
  const fs::path d = freshFolder("rename");
  fs::create_directories(d / "c.json" / "inside");
  try {
    travex::writeTextAtomically(d / "c.json", "{}");
    FAIL() << "the rename onto a folder should fail";
  } catch (const travex::InvalidInput& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("c.json: cannot write: "), std::string::npos) << what;
    EXPECT_EQ(what.find("Success"), std::string::npos) << what;
  }
  EXPECT_EQ(entries(d), 1u);  // only the folder; the temporary is gone
  fs::remove_all(d);
}

TEST(AtomicFile, AWriteCutShortByTheFileSizeLimitIsAnErrorAndLeavesNothing) {
  // A stream reports a full disk (or a file-size limit) only on its last flush: the text was
  // "written" and the truncated temporary renamed into place before writeStreamAtomically.
  const fs::path d = freshFolder("limit");
  const bool ok = travex::test::underFileSizeLimit(4096, [&] {
    try {
      travex::writeTextAtomically(d / "big.json", std::string(100000, 'x'));
      std::cerr << "no error for a write beyond the limit\n";
      return false;
    } catch (const travex::InvalidInput& e) {
      const std::string what = e.what();
      if (what.find("big.json: write failed: File too large") == std::string::npos) {
        std::cerr << "message: " << what << "\n";
        return false;
      }
    }
    if (entries(d) != 0) std::cerr << "files left in " << d << "\n";
    return entries(d) == 0;
  });
  EXPECT_TRUE(ok);
  // Within the limit the same write succeeds.
  EXPECT_TRUE(travex::test::underFileSizeLimit(1 << 20, [&] {
    travex::writeTextAtomically(d / "big.json", std::string(100000, 'x'));
    return fs::file_size(d / "big.json") == 100000u;
  }));
  fs::remove_all(d);
}

TEST(AtomicFile, ASignalHandlerRemovesTheTemporariesOfWritesInProgress) {
  const fs::path d = freshFolder("signal");
  const fs::path kept = d / "kept.txt";
  std::ofstream(kept) << "a finished output";
  {
    // A write in progress: its temporary is registered while the writer runs.
    travex::writeAtomically(d / "out.txt", [&](const fs::path& tmp) {
      std::ofstream(tmp) << "half";
      travex::removeTemporaryFilesForSignal();  // what the handler does
      EXPECT_FALSE(fs::exists(tmp));
      std::ofstream(tmp) << "whole";  // (the process would have died; here it goes on)
    });
  }
  EXPECT_EQ(slurp(d / "out.txt"), "whole");
  // Once the write is done its slot is free: a later call removes nothing of it.
  travex::removeTemporaryFilesForSignal();
  EXPECT_TRUE(fs::exists(d / "out.txt"));
  EXPECT_TRUE(fs::exists(kept));
  EXPECT_EQ(entries(d), 2u);
  {
    const travex::TemporaryFileGuard guard(d / "scratch");
    std::ofstream(d / "scratch") << "x";
    travex::removeTemporaryFilesForSignal();
    EXPECT_FALSE(fs::exists(d / "scratch"));
  }
  fs::remove_all(d);
}
