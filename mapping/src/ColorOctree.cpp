#include "travex/mapping/ColorOctree.hpp"

#include <octomap/ColorOcTree.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <unordered_map>
#include <utility>
#include <vector>

#include "travex/core/AtomicFile.hpp"
#include "travex/core/Error.hpp"
#include "travex/core/Format.hpp"

namespace travex::mapping {

namespace {
/// Sum of the colours fused into one voxel (the running mean is sum / count).
struct ColorSum {
  std::uint32_t count = 0;
  float r = 0, g = 0, b = 0;
  std::uint64_t frame = 0;  ///< the last insertCloud that touched the voxel
};
/// The voxel OctoMap's insertPointCloud puts p in: it casts rays to float points (point3d), and
/// a coordinate on a voxel face (a 1 cm LAS lattice at 5 cm voxels) rounds to one side in float
/// and to the other in double, so colours keyed by the double coordinates landed on a neighbour
/// of the occupied voxel. Every lookup therefore goes through the same float point.
octomap::point3d toPoint3d(const Position3& p) {
  return octomap::point3d(static_cast<float>(p.x()), static_cast<float>(p.y()),
                          static_cast<float>(p.z()));
}
std::uint8_t meanChannel(float sum, std::uint32_t n) {
  return static_cast<std::uint8_t>(
      std::lround(std::clamp(sum / static_cast<float>(n), 0.0f, 255.0f)));
}
}  // namespace

struct ColorOctree::Impl {
  std::unique_ptr<octomap::ColorOcTree> tree;
  std::unordered_map<octomap::OcTreeKey, ColorSum, octomap::OcTreeKey::KeyHash> colors;
  bool file_colors = false;  ///< colours came from a file: non-white = one observation
  std::uint64_t frames = 0;  ///< insertCloud calls so far

  explicit Impl(double resolution) : tree(std::make_unique<octomap::ColorOcTree>(resolution)) {}
  Impl(const Impl& o)
      : tree(std::make_unique<octomap::ColorOcTree>(*o.tree)),
        colors(o.colors),
        file_colors(o.file_colors) {}
};

ColorOctree::ColorOctree(double resolution) {
  if (!(resolution > 0.0) || !std::isfinite(resolution))
    throw InvalidConfig("octree resolution must be positive (got " + formatNumber(resolution) +
                        " m)");
  impl_ = std::make_unique<Impl>(resolution);
}
ColorOctree::ColorOctree(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ColorOctree::~ColorOctree() = default;
ColorOctree::ColorOctree(const ColorOctree& other) : impl_(std::make_unique<Impl>(*other.impl_)) {}
ColorOctree& ColorOctree::operator=(const ColorOctree& other) {
  if (this != &other) impl_ = std::make_unique<Impl>(*other.impl_);
  return *this;
}
ColorOctree::ColorOctree(ColorOctree&&) noexcept = default;
ColorOctree& ColorOctree::operator=(ColorOctree&&) noexcept = default;

void ColorOctree::insertCloud(const perception::ColoredCloud& cloud_map, double max_range,
                              bool discretize) {
  auto& tree = *impl_->tree;
  const std::size_t n = cloud_map.size();
  octomap::Pointcloud scan;
  scan.reserve(n);
  for (const auto& p : cloud_map.points)
    if (p.allFinite()) scan.push_back(toPoint3d(p));
  if (scan.size() == 0) return;
  const octomap::point3d origin = toPoint3d(cloud_map.sensor_origin);
  tree.insertPointCloud(scan, origin, max_range > 0.0 ? max_range : -1.0, /*lazy_eval=*/false,
                        discretize);
  if (!cloud_map.hasColor() || cloud_map.colors.size() != n) return;
  // Sum the frame's colours per voxel first, then set each touched voxel's mean once: a frame
  // puts many points in one voxel, and the tree search per point cost more than the sums.
  const std::uint64_t frame = ++impl_->frames;
  std::vector<std::pair<octomap::OcTreeKey, const ColorSum*>> touched;
  for (std::size_t k = 0; k < n; ++k) {
    const auto& p = cloud_map.points[k];
    if (!p.allFinite()) continue;
    octomap::OcTreeKey key;
    if (!tree.coordToKeyChecked(toPoint3d(p), key)) continue;
    // The ray was cut, as OctoMap decides it: from the float end point, or from the end voxel's
    // centre when the cloud was discretized (computeDiscreteUpdate).
    const octomap::point3d end = discretize ? tree.keyToCoord(key) : toPoint3d(p);
    if (max_range > 0.0 && (end - origin).norm() > max_range) continue;
    auto& sum = impl_->colors[key];  // unordered_map: element addresses survive rehashing
    const Rgb8& c = cloud_map.colors[k];
    ++sum.count;
    sum.r += c.r;
    sum.g += c.g;
    sum.b += c.b;
    if (sum.frame != frame) {
      sum.frame = frame;
      touched.emplace_back(key, &sum);
    }
  }
  for (const auto& [key, sum] : touched)
    if (auto* node = tree.search(key))
      node->setColor(meanChannel(sum->r, sum->count), meanChannel(sum->g, sum->count),
                     meanChannel(sum->b, sum->count));
}

void ColorOctree::write(const std::filesystem::path& ot_file) const {
  // Through a checked stream: OctoMap's write(filename) returns true for a file cut short by a
  // full disk, and prints its own line when it cannot open one.
  writeStreamAtomically(ot_file, [&](std::ostream& out) {
    if (!impl_->tree->write(out))
      throw InvalidInput(ot_file.string() + ": cannot write the octree");
  });
}

void ColorOctree::writeBinary(const std::filesystem::path& bt_file) const {
  writeStreamAtomically(bt_file, [&](std::ostream& out) {
    if (!writeBinary(out))
      throw InvalidInput(bt_file.string() + ": cannot write the binary octree");
  });
}

bool ColorOctree::writeBinary(std::ostream& out) const {
  return impl_->tree->writeBinaryConst(out);
}

ColorOctree ColorOctree::read(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw InvalidInput(file.string() + ": no such octree file");
  const std::string ext = file.extension().string();
  auto impl = std::make_unique<Impl>(0.1);
  if (ext == ".bt") {
    // The binary stream holds occupancy only; readBinary accepts any tree id in the header.
    if (!impl->tree->readBinary(file.string()))
      throw InvalidInput(file.string() + ": not a readable OctoMap binary (.bt) file");
    return ColorOctree(std::move(impl));
  }
  if (ext != ".ot")
    throw InvalidInput(file.string() + ": unknown octree format (expected .ot or .bt)");
  std::unique_ptr<octomap::AbstractOcTree> any(octomap::AbstractOcTree::read(file.string()));
  if (!any) throw InvalidInput(file.string() + ": not a readable OctoMap (.ot) file");
  if (auto* color = dynamic_cast<octomap::ColorOcTree*>(any.get())) {
    impl->tree.reset(color);
    any.release();
    impl->file_colors = true;
    return ColorOctree(std::move(impl));
  }
  if (auto* occ = dynamic_cast<octomap::OcTree*>(any.get())) {
    // Convert through the binary stream (max-likelihood occupancy, same structure).
    std::stringstream ss;
    if (!occ->writeBinaryConst(ss) || !impl->tree->readBinary(ss))
      throw InvalidInput(file.string() + ": cannot convert the OcTree");
    return ColorOctree(std::move(impl));
  }
  throw InvalidInput(file.string() + ": tree type '" + any->getTreeType() +
                     "' is neither ColorOcTree nor OcTree");
}

std::size_t ColorOctree::nodeCount() const { return impl_->tree->size(); }
std::size_t ColorOctree::leafCount() const { return impl_->tree->getNumLeafNodes(); }
double ColorOctree::resolution() const { return impl_->tree->getResolution(); }

std::size_t ColorOctree::coloredVoxelCount() const {
  std::size_t n = impl_->colors.size();
  if (impl_->file_colors)
    for (auto it = impl_->tree->begin_leafs(), end = impl_->tree->end_leafs(); it != end; ++it)
      if (it->isColorSet() && !impl_->colors.count(it.getKey())) ++n;
  return n;
}

std::optional<double> ColorOctree::occupancy(const Position3& p_map) const {
  octomap::OcTreeKey key;
  if (!impl_->tree->coordToKeyChecked(toPoint3d(p_map), key)) return std::nullopt;
  const auto* node = impl_->tree->search(key);
  if (!node) return std::nullopt;
  return node->getOccupancy();
}

std::optional<Rgb8> ColorOctree::colorAt(const Position3& p_map) const {
  octomap::OcTreeKey key;
  if (!impl_->tree->coordToKeyChecked(toPoint3d(p_map), key)) return std::nullopt;
  const auto it = impl_->colors.find(key);
  if (it != impl_->colors.end() && it->second.count > 0)
    return Rgb8{meanChannel(it->second.r, it->second.count),
                meanChannel(it->second.g, it->second.count),
                meanChannel(it->second.b, it->second.count)};
  if (!impl_->file_colors) return std::nullopt;
  const auto* node = impl_->tree->search(key);
  if (!node || !node->isColorSet()) return std::nullopt;
  const auto c = node->getColor();
  return Rgb8{c.r, c.g, c.b};
}

}  // namespace travex::mapping
