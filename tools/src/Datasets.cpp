#include "Datasets.hpp"

#include <cstdlib>
#include <system_error>

#include "travex/core/Error.hpp"

namespace travex::tools {

namespace fs = std::filesystem;

std::vector<DatasetRoot> datasetRoots() {
  std::vector<DatasetRoot> roots;
  if (const char* env = std::getenv("TRAVEX_DATASETS"); env != nullptr && *env != '\0')
    roots.push_back({fs::path(env), "$TRAVEX_DATASETS"});
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec && exe.has_parent_path())
    roots.push_back({(exe.parent_path() / TRAVEX_INSTALLED_DATASETS_FROM_BIN).lexically_normal(),
                     "the install beside the executable"});
  roots.push_back({fs::path(TRAVEX_SOURCE_DATASETS), "the source tree"});
  return roots;
}

fs::path findDataset(const std::string& relative) {
  std::string tried;
  for (const DatasetRoot& root : datasetRoots()) {
    const fs::path candidate = root.path / relative;
    std::error_code ec;
    if (fs::exists(candidate, ec)) return candidate;
    tried += (tried.empty() ? "" : ", ") + candidate.string() + " (" + root.origin + ")";
  }
  throw InvalidInput("the built-in dataset " + relative + " is missing: tried " + tried +
                     "; install travex or set TRAVEX_DATASETS to a folder holding worlds/");
}

}  // namespace travex::tools
