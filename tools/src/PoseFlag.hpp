#pragma once
// Parsing of pose flags "x,y,z,qw,qx,qy,qz" (translation [m], then a unit quaternion w,x,y,z)
// shared by `travex map --pose`, `travex evaluate --transform` and `travex world --pose`.

#include <Eigen/Geometry>
#include <cmath>
#include <sstream>
#include <string>

#include "Common.hpp"
#include "travex/core/Error.hpp"
#include "travex/core/Format.hpp"
#include "travex/perception/CloudSource.hpp"

namespace travex::tools {

/// @throws InvalidConfig naming `flag` for a wrong count, a non-number or a non-finite one, a
///         non-unit quaternion, or a translation beyond perception::kMaxAbsCoordinate.
inline Eigen::Affine3d parsePoseFlag(const std::string& text, const std::string& flag) {
  const auto v = parseNumberList(text, 7, flag);
  const Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
  if (std::abs(q.norm() - 1.0) > 1e-3) {
    std::ostringstream s;
    s << flag << ": quaternion qw,qx,qy,qz must have unit norm, has " << q.norm();
    throw InvalidConfig(s.str());
  }
  // Beyond the readers' coordinate bound the points' local offsets vanish in double precision
  // (a translation of 1e300 m mapped 13704 points into 5 cells).
  const Eigen::Vector3d t(v[0], v[1], v[2]);
  if (t.cwiseAbs().maxCoeff() > perception::kMaxAbsCoordinate)
    throw InvalidConfig(flag + ": translation " + formatNumber(t.cwiseAbs().maxCoeff()) +
                        " m is beyond ±" + formatNumber(perception::kMaxAbsCoordinate) + " m");
  Eigen::Affine3d T = Eigen::Affine3d::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = t;
  return T;
}

}  // namespace travex::tools
