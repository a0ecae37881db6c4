#include "travex/mapping/MapExport.hpp"

#include <fcntl.h>
#include <octomap/OcTree.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "travex/core/AtomicFile.hpp"
#include "travex/core/Error.hpp"

namespace travex::mapping {

namespace fs = std::filesystem;

namespace {

/// Appends a float as 4 little-endian bytes, whatever the host's byte order.
void putFloatLE(std::vector<char>& buf, float v) {
  std::uint32_t u;
  std::memcpy(&u, &v, sizeof u);
  for (int k = 0; k < 4; ++k) buf.push_back(static_cast<char>((u >> (8 * k)) & 0xFFu));
}

std::uint8_t channel(float v) {
  if (!std::isfinite(v)) return kPlyUncoloredGrey;
  return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0f, 255.0f)));
}

/// Writes `header` then `body` to `tmp`, naming `target` in errors.
void writeBytes(const fs::path& tmp, const fs::path& target, const std::string& header,
                const std::vector<char>& body) {
  std::ofstream out(tmp, std::ios::binary);
  if (!out) throw InvalidInput(target.string() + ": cannot open for writing");
  out.write(header.data(), static_cast<std::streamsize>(header.size()));
  out.write(body.data(), static_cast<std::streamsize>(body.size()));
  out.close();
  if (!out) throw InvalidInput(target.string() + ": write failed");
}

/// Silences the process's stderr (fd 2) while alive. The system OctoMap library is built with its
/// debug output on: writeBinaryConst and readBinary print "Reading binary octree type …" and
/// " done." to stderr, which would put three stray lines into every `travex map` run. Failures
/// are detected through the return values and reported as InvalidInput instead.
class QuietStderr {
 public:
  QuietStderr() {
    std::cerr.flush();
    std::fflush(stderr);
    saved_ = ::dup(2);
    const int null = ::open("/dev/null", O_WRONLY);
    if (saved_ >= 0 && null >= 0) ::dup2(null, 2);
    if (null >= 0) ::close(null);
  }
  ~QuietStderr() {
    std::cerr.flush();
    std::fflush(stderr);
    if (saved_ >= 0) {
      ::dup2(saved_, 2);
      ::close(saved_);
    }
  }
  QuietStderr(const QuietStderr&) = delete;
  QuietStderr& operator=(const QuietStderr&) = delete;

 private:
  int saved_ = -1;
};

std::string number(double v) {
  std::ostringstream s;
  s << std::setprecision(15) << v;
  return s.str();
}

}  // namespace

PlyExportStats writeGridPly(const ElevationGrid& grid, const fs::path& ply_file,
                            const Eigen::Vector3d& local_origin) {
  const GridGeometry& g = grid.geometry();
  const Layer& h = grid.elevation();
  const Layer &r = grid.colorR(), &gr = grid.colorG(), &b = grid.colorB();
  PlyExportStats stats;
  std::vector<char> body;
  body.reserve(grid.knownCount() * 15);
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) {
      const float z = h(ix, iy);
      if (!std::isfinite(z)) continue;
      const Position2 c = g.center(ix, iy);
      putFloatLE(body, static_cast<float>(c.x()));
      putFloatLE(body, static_cast<float>(c.y()));
      putFloatLE(body, z);
      const bool colored =
          std::isfinite(r(ix, iy)) && std::isfinite(gr(ix, iy)) && std::isfinite(b(ix, iy));
      body.push_back(static_cast<char>(colored ? channel(r(ix, iy)) : kPlyUncoloredGrey));
      body.push_back(static_cast<char>(colored ? channel(gr(ix, iy)) : kPlyUncoloredGrey));
      body.push_back(static_cast<char>(colored ? channel(b(ix, iy)) : kPlyUncoloredGrey));
      ++stats.points;
      stats.uncolored += !colored;
    }
  // Only a vertex element: no camera element (which PCL's PLYWriter adds unless told not to and
  // which MeshLab warns about), no faces. Comments are ignored by CloudCompare and MeshLab.
  std::ostringstream hd;
  hd << "ply\nformat binary_little_endian 1.0\n"
     << "comment travex map: one vertex per known grid cell (cell centre x, y; elevation z) [m]\n"
     << "comment resolution " << number(g.resolution) << " m; cells without colour are grey "
     << int{kPlyUncoloredGrey} << "\n"
     << "comment local_origin " << number(local_origin.x()) << " " << number(local_origin.y())
     << " " << number(local_origin.z()) << " (add to x y z for the inputs' coordinates)\n"
     << "element vertex " << stats.points << "\n"
     << "property float x\nproperty float y\nproperty float z\n"
     << "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  writeAtomically(ply_file,
                  [&](const fs::path& tmp) { writeBytes(tmp, ply_file, hd.str(), body); });
  return stats;
}

MapServerExportStats writeMapServerMap(const ElevationGrid& grid, const fs::path& yaml_file,
                                       const Eigen::Vector3d& local_origin) {
  const GridGeometry& g = grid.geometry();
  const Layer& pass = grid.passability();
  MapServerExportStats stats;
  stats.width = g.width;
  stats.height = g.height;
  std::vector<char> pixels;
  pixels.reserve(static_cast<std::size_t>(g.width) * static_cast<std::size_t>(g.height));
  for (int row = 0; row < g.height; ++row) {  // row 0 = the top = the largest iy
    const int iy = g.height - 1 - row;
    for (int ix = 0; ix < g.width; ++ix) {
      const float p = pass(ix, iy);
      std::uint8_t grey = kPgmUnknown;
      if (std::isfinite(p)) grey = p >= 0.5f ? kPgmFree : kPgmOccupied;
      stats.free += grey == kPgmFree;
      stats.occupied += grey == kPgmOccupied;
      stats.unknown += grey == kPgmUnknown;
      pixels.push_back(static_cast<char>(grey));
    }
  }
  fs::path pgm_file = yaml_file;
  pgm_file.replace_extension(".pgm");
  std::ostringstream head;
  head << "P5\n# travex map: passability, " << number(g.resolution) << " m/pix\n"
       << g.width << " " << g.height << "\n255\n";
  writeAtomically(pgm_file,
                  [&](const fs::path& tmp) { writeBytes(tmp, pgm_file, head.str(), pixels); });

  std::ostringstream y;
  y << "# ROS map_server map written by travex map: the passability layer (Eqs. 7-9),\n"
    << "# free " << int{kPgmFree} << " = passable, occupied " << int{kPgmOccupied}
    << " = obstacle, " << int{kPgmUnknown} << " = unknown.\n"
    << "# local_origin: [" << number(local_origin.x()) << ", " << number(local_origin.y()) << ", "
    << number(local_origin.z()) << "] (add to origin for the inputs' coordinates)\n"
    << "image: " << pgm_file.filename().string() << "\n"
    << "mode: trinary\n"
    << "resolution: " << number(g.resolution) << "\n"
    << "origin: [" << number(g.origin.x()) << ", " << number(g.origin.y()) << ", 0.0]\n"
    << "negate: 0\n"
    << "occupied_thresh: " << kMapServerOccupiedThresh << "\n"
    << "free_thresh: " << kMapServerFreeThresh << "\n";
  writeTextAtomically(yaml_file, y.str());
  return stats;
}

BtExportStats writeOccupancyBt(const ColorOctree& octree, const fs::path& bt_file) {
  BtExportStats stats;
  // The colour tree's binary stream (in memory: two bits a node), then an OcTree read from it
  // and written with its own id through a checked stream.
  octomap::OcTree tree(octree.resolution());
  {
    const QuietStderr quiet;
    std::stringstream binary;
    if (!octree.writeBinary(binary) || !tree.readBinary(binary))
      throw InvalidInput(bt_file.string() + ": cannot convert the colour octree");
  }
  writeStreamAtomically(bt_file, [&](std::ostream& out) {
    const QuietStderr quiet;
    if (!tree.writeBinaryConst(out))
      throw InvalidInput(bt_file.string() + ": cannot write the binary octree");
  });
  stats.nodes = tree.size();
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it)
    stats.occupied_leaves += tree.isNodeOccupied(*it);
  return stats;
}

}  // namespace travex::mapping
