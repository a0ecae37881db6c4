#include "travex/perception/CloudInputs.hpp"

#include <system_error>

#include "travex/core/Error.hpp"
#include "travex/core/Progress.hpp"
#include "travex/perception/LocalOrigin.hpp"

namespace travex::perception {

namespace {

double fractionRead(const CloudSource& s) {
  const auto total = s.recordsTotal();
  if (!total || *total == 0) return 0.0;
  return std::min(1.0, static_cast<double>(s.recordsRead()) / static_cast<double>(*total));
}

}  // namespace

CloudInputs::CloudInputs(std::vector<std::filesystem::path> paths, Options options)
    : paths_(std::move(paths)), options_(std::move(options)) {
  if (paths_.empty()) throw InvalidInput("no input cloud given");
  // Cheap checks of every input first, so a typo in the last name fails before a long read.
  for (const auto& p : paths_) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(p, ec))
      throw InvalidInput(p.string() + (std::filesystem::exists(p, ec) ? ": not a regular file"
                                                                      : ": no such file"));
    if (!isCloudFormat(p))
      throw InvalidInput(p.string() + ": unknown point-cloud format '" + p.extension().string() +
                         "'");
  }

  FrameFilter::Options first_pass = options_.filter;
  first_pass.voxel_size = 0.0;
  first_pass.outlier_neighbors = 0;
  first_pass.bounds.reset();
  FrameFilter filter(first_pass);

  Eigen::AlignedBox3d first_box, all_box, origins;
  std::size_t cached_points = 0;
  cache_.resize(paths_.size());
  organized_.assign(paths_.size(), false);
  Progress progress("reading clouds", static_cast<double>(paths_.size()), options_.progress);
  for (std::size_t i = 0; i < paths_.size(); ++i) {
    auto source = openCloud(paths_[i]);
    bool first = true;
    int last_scan = -1;
    while (auto chunk = source->next(options_.chunk_points)) {
      if (first) organized_[i] = chunk->organized();
      first = false;
      if (chunk->scan_index != last_scan) {
        ++scans_;
        last_scan = chunk->scan_index;
      }
      if (chunk->stamp != 0.0) stamped_ = true;
      const FilteredFrame f = filter.process(*chunk, mapFromFrame(*chunk), Eigen::Vector3d::Zero(),
                                             options_.sensor_origin);
      origins.extend(f.cloud.sensor_origin);
      for (const auto& p : f.cloud.points) {
        all_box.extend(p);
        if (i == 0) first_box.extend(p);
      }
      if (cached_ && cached_points + chunk->size() <= options_.cache_points) {
        cached_points += chunk->size();
        cache_[i].push_back(std::move(*chunk));
      } else if (cached_) {
        cached_ = false;
        cache_.clear();
        cache_.shrink_to_fit();
      }
      progress.update(static_cast<double>(i) + fractionRead(*source));
    }
    records_ += source->recordsRead();
    reader_rejected_ += source->rejected();
    reader_invalid_ += source->invalidDelivered();
  }
  progress.finish();
  if (all_box.isEmpty())
    throw InvalidInput(paths_.front().string() +
                       (paths_.size() > 1 ? " and the other inputs" : "") +
                       ": no point survives the range and field-of-view crops");
  local_origin_ = options_.local_origin ? *options_.local_origin
                                        : chooseLocalOrigin(first_box, all_box, options_.cell_size);
  bounds_ = Eigen::AlignedBox3d(all_box.min() - local_origin_, all_box.max() - local_origin_);
  origin_bounds_ =
      Eigen::AlignedBox3d(origins.min() - local_origin_, origins.max() - local_origin_);
}

Eigen::AlignedBox3d CloudInputs::unshiftedBounds() const {
  return Eigen::AlignedBox3d(bounds_.min() + local_origin_, bounds_.max() + local_origin_);
}

Eigen::Affine3d CloudInputs::mapFromFrame(const ColoredCloud& chunk) const {
  Eigen::Affine3d T_map_frame = Eigen::Affine3d::Identity();
  if (options_.pose) T_map_frame = *options_.pose * chunk.T_frame_sensor.inverse(Eigen::Affine);
  if (options_.transform) T_map_frame = *options_.transform * T_map_frame;
  return T_map_frame;
}

RejectCounts CloudInputs::forEachFrame(
    const std::function<void(FilteredFrame& frame, const FrameInfo& info)>& fn) {
  FrameFilter filter(options_.filter);
  RejectCounts rejected;
  std::size_t global_scan = 0, done = 0;
  bool any_scan = false;
  Progress progress("mapping", static_cast<double>(records_), options_.progress);
  const bool synth_stamps = !stamped_ && options_.scan_period > 0.0;
  for (std::size_t i = 0; i < paths_.size(); ++i) {
    int last_scan = -1;
    const auto handle = [&](ColoredCloud& chunk) {
      if (chunk.scan_index != last_scan) {
        if (any_scan) ++global_scan;
        any_scan = true;
        last_scan = chunk.scan_index;
      }
      if (synth_stamps) chunk.stamp = static_cast<double>(global_scan) * options_.scan_period;
      FilteredFrame frame =
          filter.process(chunk, mapFromFrame(chunk), local_origin_, options_.sensor_origin);
      rejected += frame.rejected;
      done += chunk.size();
      const FrameInfo info{i, chunk.scan_index, global_scan, organized_[i]};
      fn(frame, info);
      progress.update(static_cast<double>(done));
    };
    if (cached_) {
      for (auto& chunk : cache_[i]) handle(chunk);
    } else {
      auto source = openCloud(paths_[i]);
      while (auto chunk = source->next(options_.chunk_points)) handle(*chunk);
    }
  }
  progress.finish();
  if (!cached_ && done + reader_rejected_.total() != records_)
    throw InvalidInput(paths_.front().string() + ": inputs changed while being read");
  return rejected;
}

}  // namespace travex::perception
