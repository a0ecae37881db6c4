#include "travex/learning/TerrainClasses.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <set>
#include <string>

#include "travex/core/Error.hpp"
#include "travex/core/Parameters.hpp"

namespace travex::learning {

namespace {

/// Distinct labels other than kNoClass, ascending.
std::vector<int> labelsOf(const IntLayer& labels) {
  std::set<int> s;
  const int* d = labels.data();
  for (Eigen::Index i = 0; i < labels.size(); ++i)
    if (d[i] != kNoClass) s.insert(d[i]);
  return {s.begin(), s.end()};
}

/// cv::Mat view (rows = height, cols = width) of a (width, height) column-major layer.
cv::Mat view(const IntLayer& l) {
  return cv::Mat(static_cast<int>(l.cols()), static_cast<int>(l.rows()), CV_32S,
                 const_cast<int*>(l.data()));
}

}  // namespace

TerrainClassesOptions TerrainClassesOptions::fromParameters(const Parameters& p) {
  TerrainClassesOptions o;
  o.erode_steps = p.getInt("erode_steps");
  o.dilate_steps = p.getInt("dilate_steps");
  o.dilate_size = p.getInt("dilate_size");
  return o;
}

TerrainClasses::TerrainClasses(Options options) : options_(options) {
  if (options.erode_steps < 0) throw InvalidConfig("erode_steps: must be non-negative");
  if (options.dilate_steps < 0) throw InvalidConfig("dilate_steps: must be non-negative");
  if (options.dilate_size < 0) throw InvalidConfig("dilate_size: must be non-negative");
}

IntLayer TerrainClasses::assign(const DescriptorTable& descriptors,
                                const std::vector<TerrainClass>& classes) {
  const GridGeometry& g = descriptors.geometry();
  IntLayer out = IntLayer::Constant(g.width, g.height, kNoClass);
  if (classes.empty()) return out;
  const int dim = descriptors.dimension();
  Eigen::MatrixXf P(dim, static_cast<Eigen::Index>(classes.size()));
  for (std::size_t c = 0; c < classes.size(); ++c) {
    if (classes[c].prototype.size() != dim)
      throw InvalidInput("terrain class " + std::to_string(classes[c].id) + ": prototype has " +
                         std::to_string(classes[c].prototype.size()) + " values, expected " +
                         std::to_string(dim));
    P.col(static_cast<Eigen::Index>(c)) = classes[c].prototype.cast<float>();
  }
  const Eigen::MatrixXf& V = descriptors.values();
  for (std::size_t j = 0; j < descriptors.size(); ++j) {
    Eigen::Index best = 0;
    (P.colwise() - V.col(static_cast<Eigen::Index>(j))).colwise().squaredNorm().minCoeff(&best);
    out.data()[descriptors.cells()[j]] = classes[static_cast<std::size_t>(best)].id;  // Eq. 17
  }
  return out;
}

IntLayer TerrainClasses::erode(const IntLayer& labels, int steps) {
  IntLayer out = IntLayer::Constant(labels.rows(), labels.cols(), kNoClass);
  if (steps <= 0) return labels;
  const cv::Mat src = view(labels);
  const cv::Mat kernel = cv::Mat::ones(3, 3, CV_8U);
  cv::Mat dst = view(out);
  for (int label : labelsOf(labels)) {
    cv::Mat mask = (src == label);  // 255 where the label is
    cv::Mat eroded;
    // Outside the grid counts as ∅: border value 0.
    cv::erode(mask, eroded, kernel, cv::Point(-1, -1), steps, cv::BORDER_CONSTANT, cv::Scalar(0));
    dst.setTo(label, eroded);
  }
  return out;
}

IntLayer TerrainClasses::dilate(const IntLayer& labels, const IntLayer& described, int steps,
                                int half_width, const std::map<int, double>& class_cost) {
  IntLayer cur = labels;
  const std::vector<int> ids = labelsOf(labels);
  if (ids.empty() || steps <= 0) return cur;
  const int w = static_cast<int>(labels.rows()), h = static_cast<int>(labels.cols());
  const int n = w * h;
  const int window = 2 * half_width + 1;
  std::vector<double> cost(ids.size(), -std::numeric_limits<double>::infinity());
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const auto it = class_cost.find(ids[k]);
    if (it != class_cost.end()) cost[k] = it->second;
  }
  std::vector<cv::Mat> counts(ids.size());
  for (int step = 0; step < steps; ++step) {
    const cv::Mat src = view(cur);
    for (std::size_t k = 0; k < ids.size(); ++k) {
      cv::Mat mask;
      cv::Mat(src == ids[k]).convertTo(mask, CV_32F, 1.0 / 255.0);
      cv::boxFilter(mask, counts[k], CV_32F, cv::Size(window, window), cv::Point(-1, -1), false,
                    cv::BORDER_CONSTANT);
    }
    IntLayer next = cur;
    const int* c = cur.data();
    const int* d = described.data();
    int* o = next.data();
    bool changed = false;
    for (int i = 0; i < n; ++i) {
      if (c[i] != kNoClass || d[i] == 0) continue;
      // Most frequent label in the window; ties → higher predicted cost, then lower id.
      int best = -1;
      long best_count = 0;
      for (std::size_t k = 0; k < ids.size(); ++k) {
        const long cnt = std::lround(counts[k].ptr<float>()[i]);
        if (cnt <= 0) continue;
        if (best < 0 || cnt > best_count ||
            (cnt == best_count && cost[k] > cost[static_cast<std::size_t>(best)])) {
          best = static_cast<int>(k);
          best_count = cnt;
        }
      }
      if (best >= 0) {
        o[i] = ids[static_cast<std::size_t>(best)];
        changed = true;
      }
    }
    cur.swap(next);
    if (!changed) break;
  }
  return cur;
}

void TerrainClasses::update(const DescriptorTable& descriptors,
                            const std::vector<TerrainClass>& classes) {
  const GridGeometry& g = descriptors.geometry();
  described_ = IntLayer::Zero(g.width, g.height);
  for (int i : descriptors.cells()) described_.data()[i] = 1;
  assigned_ = assign(descriptors, classes);
  learning_ = erode(assigned_, options_.erode_steps);
  planning_ = learning_;
}

void TerrainClasses::dilate(const std::map<int, double>& class_cost) {
  planning_ =
      dilate(learning_, described_, options_.dilate_steps, options_.dilate_size, class_cost);
}

void TerrainClasses::restore(IntLayer assigned, IntLayer learning, IntLayer planning,
                             IntLayer described) {
  assigned_ = std::move(assigned);
  learning_ = std::move(learning);
  planning_ = std::move(planning);
  described_ = std::move(described);
}

}  // namespace travex::learning
