// writeAtomically / writeTextAtomically: a complete file or none, and the reason on failure.

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <stdexcept>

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
