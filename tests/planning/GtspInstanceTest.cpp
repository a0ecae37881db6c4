#include <gtest/gtest.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "travex/core/Error.hpp"
#include "travex/planning/GtspInstance.hpp"

using travex::InvalidInput;
using namespace travex::planning;
namespace fs = std::filesystem;

namespace {

const fs::path kGtsplib = fs::path(TRAVEX_SHARED_DATA) / "gtsplib";

/// A scratch folder removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("travex_gtsp_instance_" +
             std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path p = path_ / name;
    std::ofstream(p) << text;
    return p;
  }

 private:
  fs::path path_;
};

// 4 nodes, sets {1,2} {3} {4}. The symmetric matrix used by every EXPLICIT format below.
const double kSym[4][4] = {{0, 3, 5, 9}, {3, 0, 4, 7}, {5, 4, 0, 2}, {9, 7, 2, 0}};
const char* kSets = "GTSP_SET_SECTION\n1 1 2 -1\n2 3 -1\n3 4 -1\nEOF\n";

std::string explicitFile(const std::string& format, const std::string& weights) {
  return "NAME : tiny\nTYPE : GTSP\nDIMENSION : 4\nGTSP_SETS : 3\nEDGE_WEIGHT_TYPE : EXPLICIT\n"
         "EDGE_WEIGHT_FORMAT : " +
         format + "\nEDGE_WEIGHT_SECTION\n" + weights + "\n" + kSets;
}

std::string triangle(bool upper, bool diag) {
  std::ostringstream s;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      const bool take = upper ? (diag ? j >= i : j > i) : (diag ? j <= i : j < i);
      if (take) s << kSym[i][j] << " ";
    }
    s << "\n";
  }
  return s.str();
}

void expectSymMatrix(const GtspInstance& inst) {
  ASSERT_EQ(inst.nodeCount(), 4);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) EXPECT_EQ(inst.cost(i, j), kSym[i][j]) << i << "," << j;
  EXPECT_TRUE(inst.symmetric());
  EXPECT_TRUE(inst.integral());
  ASSERT_EQ(inst.setCount(), 3);
  EXPECT_EQ(inst.set(0), (std::vector<int>{0, 1}));
  EXPECT_EQ(inst.set(1), (std::vector<int>{2}));
  EXPECT_EQ(inst.setOf(3), 2);
}

/// Expects readGtsplib to throw InvalidInput whose one-line message names the file and `what`.
void expectInvalid(const fs::path& file, const std::string& what) {
  try {
    (void)readGtsplib(file);
    FAIL() << "no exception for " << file << " (expected: " << what << ")";
  } catch (const InvalidInput& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(file.string()), std::string::npos) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << "message: " << msg << "\nexpected: " << what;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
}

const std::string kEucHeader =
    "NAME: euc\nTYPE: GTSP\nDIMENSION: 4\nGTSP_SETS: 2\nEDGE_WEIGHT_TYPE: EUC_2D\n";
const std::string kEucCoords = "NODE_COORD_SECTION\n1 0 0\n2 3 4\n3 1 1\n4 2.5 0\n";

}  // namespace

TEST(GtspInstance, ConstructorValidatesThePartition) {
  const std::vector<double> w(9, 1.0);
  EXPECT_NO_THROW(GtspInstance("ok", 3, w, {{0, 2}, {1}}));
  EXPECT_THROW(GtspInstance("dup", 3, w, {{0, 1}, {1, 2}}), InvalidInput);
  EXPECT_THROW(GtspInstance("none", 3, w, {{0}, {1}}), InvalidInput);
  EXPECT_THROW(GtspInstance("empty", 3, w, {{0, 1, 2}, {}}), InvalidInput);
  EXPECT_THROW(GtspInstance("range", 3, w, {{0, 1, 3}}), InvalidInput);
  EXPECT_THROW(GtspInstance("size", 3, std::vector<double>(8, 1.0), {{0, 1, 2}}), InvalidInput);
  std::vector<double> bad = w;
  bad[5] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(GtspInstance("inf", 3, bad, {{0, 1, 2}}), InvalidInput);
}

TEST(GtspInstance, TourCostAndValidity) {
  std::vector<double> w = {0, 1, 2, 10, 0, 3, 20, 30, 0};  // asymmetric
  const GtspInstance inst("t", 3, w, {{0}, {1}, {2}});
  EXPECT_FALSE(inst.symmetric());
  EXPECT_EQ(inst.tourCost({0, 1, 2}), 1 + 3 + 20);
  EXPECT_EQ(inst.tourCost({0, 2, 1}), 2 + 30 + 10);
  EXPECT_EQ(inst.tourCost({1}), 0.0);
  EXPECT_TRUE(inst.isTour({2, 0, 1}));
  EXPECT_FALSE(inst.isTour({0, 1}));
  EXPECT_FALSE(inst.isTour({0, 1, 1}));
  EXPECT_FALSE(inst.isTour({0, 1, 3}));
}

TEST(GtspInstance, ReadsEuc2dWithTsplibRounding) {
  TempDir dir;
  const auto f = dir.write(
      "euc.gtsp", kEucHeader + kEucCoords + "GTSP_SET_SECTION:\n1 1 3 -1\n2 2 4 -1\nEOF\n");
  const GtspInstance inst = readGtsplib(f);
  EXPECT_EQ(inst.name(), "euc");
  EXPECT_EQ(inst.cost(0, 1), 5.0);  // 3-4-5
  EXPECT_EQ(inst.cost(0, 2), 1.0);  // √2 = 1.41 → 1
  EXPECT_EQ(inst.cost(1, 2), 4.0);  // √13 = 3.61 → 4
  EXPECT_EQ(inst.cost(0, 3), 3.0);  // 2.5 → 3 (nint rounds halves up)
  EXPECT_EQ(inst.cost(3, 0), 3.0);
  EXPECT_EQ(inst.cost(2, 2), 0.0);
  EXPECT_EQ(inst.set(0), (std::vector<int>{0, 2}));
  EXPECT_EQ(inst.set(1), (std::vector<int>{1, 3}));
}

TEST(GtspInstance, ReadsEveryExplicitFormat) {
  TempDir dir;
  std::ostringstream full;
  for (auto& row : kSym) {
    for (double x : row) full << x << " ";
    full << "\n";
  }
  expectSymMatrix(readGtsplib(dir.write("full.gtsp", explicitFile("FULL_MATRIX", full.str()))));
  expectSymMatrix(
      readGtsplib(dir.write("ur.gtsp", explicitFile("UPPER_ROW", triangle(true, false)))));
  expectSymMatrix(
      readGtsplib(dir.write("lr.gtsp", explicitFile("LOWER_ROW", triangle(false, false)))));
  expectSymMatrix(
      readGtsplib(dir.write("udr.gtsp", explicitFile("UPPER_DIAG_ROW", triangle(true, true)))));
  expectSymMatrix(
      readGtsplib(dir.write("ldr.gtsp", explicitFile("LOWER_DIAG_ROW", triangle(false, true)))));
  // The _COL formats list the transposed order: UPPER_COL holds the numbers of LOWER_ROW.
  expectSymMatrix(
      readGtsplib(dir.write("uc.gtsp", explicitFile("UPPER_COL", triangle(false, false)))));
  // All numbers on one line reads the same.
  std::string one_line = triangle(true, true);
  for (char& c : one_line)
    if (c == '\n') c = ' ';
  expectSymMatrix(readGtsplib(dir.write("one.gtsp", explicitFile("UPPER_DIAG_ROW", one_line))));
}

TEST(GtspInstance, FullMatrixKeepsAsymmetry) {
  TempDir dir;
  const auto f = dir.write("a.gtsp",
                           "NAME: a\nTYPE: AGTSP\nDIMENSION: 3\nGTSP_SETS: 2\n"
                           "EDGE_WEIGHT_TYPE: EXPLICIT\nEDGE_WEIGHT_FORMAT: FULL_MATRIX\n"
                           "EDGE_WEIGHT_SECTION\n0 1 2\n3 0 4\n5 6 0\n"
                           "GTSP_SET_SECTION\n1 1 -1\n2 2 3 -1\nEOF\n");
  const GtspInstance inst = readGtsplib(f);
  EXPECT_FALSE(inst.symmetric());
  EXPECT_EQ(inst.cost(0, 1), 1.0);
  EXPECT_EQ(inst.cost(1, 0), 3.0);
  EXPECT_EQ(inst.cost(2, 1), 6.0);
}

TEST(GtspInstance, TypeTspWithSetsReadsAsGtsp) {
  TempDir dir;
  // As 207si1032's header: NAME differs from the file, TYPE says TSP with a comment.
  const auto f = dir.write("207x.gtsp",
                           "NAME: si4\nTYPE: TSP (M.~Hofmeister)\nDIMENSION: 4\nGTSP_SETS : 3\n"
                           "EDGE_WEIGHT_TYPE: EXPLICIT\nEDGE_WEIGHT_FORMAT: UPPER_DIAG_ROW\n"
                           "DISPLAY_DATA_TYPE: NO_DISPLAY\nEDGE_WEIGHT_SECTION\n" +
                               triangle(true, true) + kSets);
  const GtspInstance inst = readGtsplib(f);
  EXPECT_EQ(inst.name(), "si4");
  expectSymMatrix(inst);
}

TEST(GtspInstance, MalformedInstancesThrowInvalidInputNamingFileAndProblem) {
  TempDir dir;
  const std::string sets = "GTSP_SET_SECTION:\n1 1 3 -1\n2 2 4 -1\nEOF\n";
  auto euc = [&](const std::string& name, const std::string& header, const std::string& body) {
    return dir.write(name, header + body);
  };
  expectInvalid(dir.write("empty.gtsp", ""), "empty file");
  expectInvalid(fs::path(dir.write("gone.gtsp", "x")).replace_filename("does_not_exist.gtsp"),
                "cannot open");
  // Bad dimension.
  expectInvalid(
      euc("dim_text.gtsp",
          "NAME: d\nTYPE: GTSP\nDIMENSION: four\nGTSP_SETS: 2\nEDGE_WEIGHT_TYPE: EUC_2D\n",
          kEucCoords + sets),
      "bad DIMENSION 'four'");
  expectInvalid(euc("dim_zero.gtsp",
                    "NAME: d\nTYPE: GTSP\nDIMENSION: 0\nGTSP_SETS: 2\nEDGE_WEIGHT_TYPE: EUC_2D\n",
                    kEucCoords + sets),
                "bad DIMENSION '0'");
  expectInvalid(euc("dim_small.gtsp",
                    "NAME: d\nTYPE: GTSP\nDIMENSION: 3\nGTSP_SETS: 2\nEDGE_WEIGHT_TYPE: EUC_2D\n",
                    kEucCoords + sets),
                "unexpected data '4 2.5 0'");
  // A DIMENSION the file cannot hold, or whose matrix would not fit in memory, is refused before
  // anything is allocated (it ended in std::bad_alloc, exit 1).
  expectInvalid(dir.write("dim_huge.gtsp",
                          "NAME: d\nTYPE: GTSP\nDIMENSION: 1000000\nGTSP_SETS: 1\n"
                          "EDGE_WEIGHT_TYPE: EXPLICIT\nEDGE_WEIGHT_FORMAT: FULL_MATRIX\n"
                          "EDGE_WEIGHT_SECTION\n0\nGTSP_SET_SECTION:\n1 1 -1\nEOF\n"),
                "DIMENSION 1000000 nodes cannot fit in a");
  expectInvalid(dir.write("dim_cap.gtsp", "NAME: d\nTYPE: GTSP\nDIMENSION: 20001\n" +
                                              std::string(50000, ' ') + "\nEOF\n"),
                "DIMENSION 20001 exceeds 20000 nodes");
  expectInvalid(
      euc("dim_missing.gtsp", "NAME: d\nTYPE: GTSP\nGTSP_SETS: 2\nEDGE_WEIGHT_TYPE: EUC_2D\n",
          kEucCoords + sets),
      "DIMENSION must be given before NODE_COORD_SECTION");
  // Sets that do not partition the nodes.
  expectInvalid(euc("two_sets.gtsp", kEucHeader,
                    kEucCoords + "GTSP_SET_SECTION:\n1 1 3 -1\n2 2 3 4 -1\nEOF\n"),
                "node 3 is in set 1 and in set 2");
  expectInvalid(
      euc("no_set.gtsp", kEucHeader, kEucCoords + "GTSP_SET_SECTION:\n1 1 3 -1\n2 2 -1\nEOF\n"),
      "node 4 is in no set");
  expectInvalid(euc("empty_set.gtsp",
                    "NAME: e\nTYPE: GTSP\nDIMENSION: 4\nGTSP_SETS: 3\nEDGE_WEIGHT_TYPE: EUC_2D\n",
                    kEucCoords + "GTSP_SET_SECTION:\n1 1 3 -1\n2 -1\n3 2 4 -1\nEOF\n"),
                "set 2 has no nodes");
  expectInvalid(euc("set_range.gtsp", kEucHeader,
                    kEucCoords + "GTSP_SET_SECTION:\n1 1 3 -1\n2 2 4 5 -1\nEOF\n"),
                "holds node 5, outside 1..4");
  expectInvalid(euc("set_count.gtsp",
                    "NAME: c\nTYPE: GTSP\nDIMENSION: 4\nEDGE_WEIGHT_TYPE: EUC_2D\nGTSP_SETS: 3\n",
                    kEucCoords + sets),
                "'EOF' is not a set id (2 of 3 sets read)");
  // Missing sections.
  expectInvalid(euc("no_sets.gtsp", kEucHeader, kEucCoords + "EOF\n"), "missing GTSP_SET_SECTION");
  expectInvalid(euc("no_coords.gtsp", kEucHeader, sets), "missing NODE_COORD_SECTION");
  expectInvalid(
      dir.write("no_weights.gtsp",
                "NAME: w\nTYPE: GTSP\nDIMENSION: 4\nGTSP_SETS: 3\nEDGE_WEIGHT_TYPE: EXPLICIT\n"
                "EDGE_WEIGHT_FORMAT: FULL_MATRIX\n" +
                    std::string(kSets)),
      "missing EDGE_WEIGHT_SECTION");
  expectInvalid(
      dir.write("no_format.gtsp",
                "NAME: w\nTYPE: GTSP\nDIMENSION: 4\nGTSP_SETS: 3\nEDGE_WEIGHT_TYPE: EXPLICIT\n"
                "EDGE_WEIGHT_SECTION\n" +
                    triangle(true, true) + kSets),
      "EDGE_WEIGHT_FORMAT must be given before EDGE_WEIGHT_SECTION");
  expectInvalid(euc("no_weight_type.gtsp", "NAME: d\nTYPE: GTSP\nDIMENSION: 4\nGTSP_SETS: 2\n",
                    kEucCoords + sets),
                "missing EDGE_WEIGHT_TYPE");
  // Non-numeric and truncated data.
  std::string bad = triangle(true, true);
  bad.replace(bad.find('7'), 1, "x7");
  expectInvalid(dir.write("nan.gtsp", explicitFile("UPPER_DIAG_ROW", bad)),
                "'x7' is not a number (weights 7 of 10)");
  expectInvalid(
      dir.write("trunc_w.gtsp",
                "NAME: t\nTYPE: GTSP\nDIMENSION: 4\nGTSP_SETS: 3\nEDGE_WEIGHT_TYPE: EXPLICIT\n"
                "EDGE_WEIGHT_FORMAT: UPPER_DIAG_ROW\nEDGE_WEIGHT_SECTION\n0 3 5 9\n0 4\n"),
      "EDGE_WEIGHT_SECTION ends after 6 of 10 weights (truncated file?)");
  expectInvalid(
      euc("trunc_sets.gtsp", kEucHeader, kEucCoords + "GTSP_SET_SECTION:\n1 1 3 -1\n2 2 4"),
      "set 2 (line 13) is not terminated by -1");
  expectInvalid(euc("trunc_coords.gtsp", kEucHeader, "NODE_COORD_SECTION\n1 0 0\n2 3 4\n3 1"),
                "NODE_COORD_SECTION ends after 8 of 12 numbers");
  expectInvalid(
      euc("bad_coord.gtsp", kEucHeader, "NODE_COORD_SECTION\n1 0 0\n2 3 4\n3 1 y\n4 0 0\n" + sets),
      "'y' is not a number");
  // Unsupported kinds.
  expectInvalid(euc("tsp.gtsp", "NAME: t\nTYPE: TSP\nDIMENSION: 4\nEDGE_WEIGHT_TYPE: EUC_2D\n",
                    kEucCoords + "EOF\n"),
                "TYPE TSP without GTSP_SETS / GTSP_SET_SECTION is not a GTSP instance");
  expectInvalid(euc("cvrp.gtsp", "NAME: t\nTYPE: CVRP\nDIMENSION: 4\nEDGE_WEIGHT_TYPE: EUC_2D\n",
                    kEucCoords + sets),
                "TYPE CVRP is not supported");
  expectInvalid(
      euc("geo.gtsp", "NAME: g\nTYPE: GTSP\nDIMENSION: 4\nGTSP_SETS: 2\nEDGE_WEIGHT_TYPE: GEO\n",
          kEucCoords + sets),
      "EDGE_WEIGHT_TYPE GEO is not supported");
  expectInvalid(dir.write("fmt.gtsp", explicitFile("FUNCTION", "1 2 3")),
                "EDGE_WEIGHT_FORMAT FUNCTION is not supported");
}

TEST(GtspInstance, ReadsEveryGtsplibInstance) {
  const fs::path dir = kGtsplib / "instances";
  if (!fs::is_directory(dir)) GTEST_SKIP() << "GTSPLIB data missing: " << dir;
  int count = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".gtsp") continue;
    const std::string stem = entry.path().stem().string();
    const GtspInstance inst = readGtsplib(entry.path());
    // GTSPLIB names are <sets><tsplib name><nodes>, e.g. 11eil51.
    std::size_t i = 0;
    while (std::isdigit(static_cast<unsigned char>(stem[i]))) ++i;
    std::size_t k = stem.size();
    while (std::isdigit(static_cast<unsigned char>(stem[k - 1]))) --k;
    EXPECT_EQ(inst.setCount(), std::stoi(stem.substr(0, i))) << stem;
    EXPECT_EQ(inst.nodeCount(), std::stoi(stem.substr(k))) << stem;
    EXPECT_TRUE(inst.integral()) << stem;
    EXPECT_TRUE(inst.symmetric()) << stem;
    int members = 0;
    for (const auto& s : inst.sets()) members += static_cast<int>(s.size());
    EXPECT_EQ(members, inst.nodeCount()) << stem;
    ++count;
  }
  EXPECT_EQ(count, 29);
}

TEST(GtspInstance, Eil51MatchesTsplibCoordinates) {
  const fs::path f = kGtsplib / "instances" / "11eil51.gtsp";
  if (!fs::exists(f)) GTEST_SKIP() << "GTSPLIB data missing: " << f;
  const GtspInstance inst = readGtsplib(f);
  EXPECT_EQ(inst.name(), "11eil51");
  // Nodes 1 (37, 52) and 2 (49, 49): nint(√153) = 12.
  EXPECT_EQ(inst.cost(0, 1), 12.0);
  // Set 8 of the file is "8 13 14 18 25 -1".
  EXPECT_EQ(inst.set(7), (std::vector<int>{12, 13, 17, 24}));
}
