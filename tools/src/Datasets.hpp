#pragma once
// Where the executables find the datasets travex ships (datasets/worlds: courtyard-small,
// courtyard-large, tiny), whether they run from the build tree or from an install whose source
// tree is gone.

#include <filesystem>
#include <string>
#include <vector>

namespace travex::tools {

/// A folder that may hold the shipped datasets (the layout of datasets/: worlds/<name>/…).
struct DatasetRoot {
  std::filesystem::path path;
  std::string origin;  ///< where it comes from, for messages ("$TRAVEX_DATASETS", "the install"…)
};

/// The folders tried, in order: $TRAVEX_DATASETS when set and not empty; the install beside this
/// executable (<prefix>/bin/../share/travex/datasets, as `cmake --install` lays it out, found
/// through /proc/self/exe, so a moved prefix works too); the source tree the executable was
/// built from (<source>/datasets).
[[nodiscard]] std::vector<DatasetRoot> datasetRoots();

/// The first existing `root / relative` of datasetRoots(), e.g. findDataset("worlds/tiny").
/// @throws InvalidInput naming `relative` and every path tried when none exists.
[[nodiscard]] std::filesystem::path findDataset(const std::string& relative);

}  // namespace travex::tools
