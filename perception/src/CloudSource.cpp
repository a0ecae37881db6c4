#include "travex/perception/CloudSource.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <sstream>
#include <system_error>

#include "Readers.hpp"
#include "travex/core/Error.hpp"
#include "travex/perception/BagReader.hpp"
#include "travex/perception/E57Reader.hpp"
#include "travex/perception/LasReader.hpp"

namespace travex::perception {

CloudSource::~CloudSource() = default;

std::string cloudExtension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

namespace {

/// The formats travex reads. A new built-in reader adds its line here (function-local, so a
/// static library never drops a registration the way self-registering globals can be dropped).
std::map<std::string, CloudSourceFactory>& formatRegistry() {
  static std::map<std::string, CloudSourceFactory> registry{
      {".pcd", detail::openPcd}, {".ply", detail::openPly}, {".ptx", detail::openPtx},
      {".e57", openE57},         {".las", openLas},         {".laz", openLaz},
      {".bag", openBag},
  };
  return registry;
}

std::string formatList() {
  std::string out;
  for (const auto& ext : cloudFormats()) out += (out.empty() ? "" : ", ") + ext;
  return out;
}

/// Wraps a reader with the checks every format shares: no absurd coordinate, at least one
/// record, at least one finite point. Counting stays with the wrapped reader.
class ValidatedSource final : public CloudSource {
 public:
  ValidatedSource(std::filesystem::path path, std::unique_ptr<CloudSource> inner)
      : path_(std::move(path)), inner_(std::move(inner)) {}

  std::optional<ColoredCloud> next(std::size_t max_points) override {
    if (done_) return std::nullopt;
    std::optional<ColoredCloud> chunk = inner_->next(std::max<std::size_t>(max_points, 1));
    if (!chunk) {
      done_ = true;
      finishChecks();
      return std::nullopt;
    }
    for (std::size_t i = 0; i < chunk->points.size(); ++i) {
      const Eigen::Vector3d& p = chunk->points[i];
      if (!p.allFinite()) continue;
      if (p.cwiseAbs().maxCoeff() > kMaxAbsCoordinate) {
        std::ostringstream msg;
        msg << path_.string() << ": point " << (delivered_ + i) << " has coordinate "
            << p.cwiseAbs().maxCoeff() << " beyond ±" << kMaxAbsCoordinate
            << " m (corrupt file or wrong unit)";
        throw InvalidInput(msg.str());
      }
      ++finite_;
    }
    delivered_ += chunk->points.size();
    return chunk;
  }
  RejectCounts rejected() const override { return inner_->rejected(); }
  RejectCounts invalidDelivered() const override { return inner_->invalidDelivered(); }
  std::size_t recordsRead() const override { return inner_->recordsRead(); }
  std::optional<std::size_t> recordsTotal() const override { return inner_->recordsTotal(); }

 private:
  void finishChecks() const {
    const std::size_t records = inner_->recordsRead();
    if (records == 0) throw InvalidInput(path_.string() + ": contains no points");
    if (finite_ == 0) {
      const RejectCounts r = inner_->rejected();
      std::ostringstream msg;
      msg << path_.string() << ": no valid point among " << records << " records ("
          << (delivered_ - finite_ + r.nan) << " NaN/Inf/invalid, " << r.no_return << " no-return)";
      throw InvalidInput(msg.str());
    }
  }

  std::filesystem::path path_;
  std::unique_ptr<CloudSource> inner_;
  std::size_t delivered_ = 0;
  std::size_t finite_ = 0;
  bool done_ = false;
};

/// Appends `b` to `a` (same scan); keeps the image layout when b continues a's rows.
void appendChunk(ColoredCloud& a, ColoredCloud&& b) {
  if (a.points.empty()) {
    a = std::move(b);
    return;
  }
  const bool rows_continue = a.organized() || (a.width > 0 && a.width == b.width);
  const bool color_ok = a.hasColor() == b.hasColor();
  a.points.insert(a.points.end(), b.points.begin(), b.points.end());
  if (color_ok && a.hasColor()) a.colors.insert(a.colors.end(), b.colors.begin(), b.colors.end());
  if (a.intensities.empty() != b.intensities.empty())
    a.intensities.clear();
  else
    a.intensities.insert(a.intensities.end(), b.intensities.begin(), b.intensities.end());
  if (!color_ok) a.colors.clear();  // mixed colour within one scan: keep geometry only
  if (rows_continue && a.width == b.width && a.width > 0) {
    a.height += b.height;
  } else {
    a.width = 0;
    a.height = 0;
  }
}

}  // namespace

void registerCloudFormat(const std::string& extension, CloudSourceFactory factory) {
  std::string ext = extension;
  if (ext.empty() || ext.front() != '.') ext = "." + ext;
  formatRegistry()[cloudExtension(std::filesystem::path("x" + ext))] = std::move(factory);
}

std::vector<std::string> cloudFormats() {
  std::vector<std::string> out;
  for (const auto& [ext, f] : formatRegistry()) out.push_back(ext);
  return out;
}

bool isCloudFormat(const std::filesystem::path& path) {
  return formatRegistry().count(cloudExtension(path)) > 0;
}

std::unique_ptr<CloudSource> openCloud(const std::filesystem::path& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) throw InvalidInput(path.string() + ": no such file");
  if (std::filesystem::is_directory(status))
    throw InvalidInput(path.string() + ": is a folder, not a point-cloud file");
  const auto it = formatRegistry().find(cloudExtension(path));
  if (it == formatRegistry().end())
    throw InvalidInput(path.string() + ": unknown point-cloud format '" +
                       path.extension().string() + "' (reads " + formatList() + ")");
  return std::make_unique<ValidatedSource>(path, it->second(path));
}

CloudFile readCloudFile(const std::filesystem::path& path) {
  auto source = openCloud(path);
  CloudFile file;
  constexpr std::size_t kChunk = std::size_t{1} << 22;
  while (auto chunk = source->next(kChunk)) {
    if (file.scans.empty() || file.scans.back().scan_index != chunk->scan_index)
      file.scans.emplace_back();
    appendChunk(file.scans.back(), std::move(*chunk));
  }
  file.rejected = source->rejected();
  file.records = source->recordsRead();
  return file;
}

ColoredCloud readCloud(const std::filesystem::path& path) {
  CloudFile file = readCloudFile(path);
  ColoredCloud all = std::move(file.scans.front());
  for (std::size_t s = 1; s < file.scans.size(); ++s) {
    ColoredCloud& b = file.scans[s];
    b.scan_index = all.scan_index;
    b.width = b.height = 0;
    all.width = all.height = 0;
    appendChunk(all, std::move(b));
  }
  return all;
}

}  // namespace travex::perception
