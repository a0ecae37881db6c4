#pragma once
// Parsing of pose flags "x,y,z,qw,qx,qy,qz" (translation [m], then a unit quaternion w,x,y,z)
// shared by `travex map --pose`, `travex evaluate --transform` and `travex world --pose`, and the
// `--sensor-origin x,y,z` flag of `travex map`, `travex world` and `travex evaluate`.

#include <CLI/CLI.hpp>
#include <Eigen/Geometry>
#include <cmath>
#include <optional>
#include <sstream>
#include <string>

#include "Common.hpp"
#include "travex/core/Error.hpp"
#include "travex/core/Format.hpp"
#include "travex/core/Types.hpp"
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

/// Adds `--sensor-origin x,y,z` as `travex map` has it: the ray-casting origin, which is also
/// the point `--max-range` measures from (docs/decisions/perception.md), replacing the one the
/// clouds record. `note` is appended to the help (what the flag does in this command).
inline CLI::Option* addSensorOriginFlag(CLI::App& app, std::optional<std::string>& text,
                                        const std::string& note = "") {
  return app.add_option(
      "--sensor-origin", text,
      "ray-casting origin x,y,z [m] (map frame, before any local-origin shift)" + note);
}

/// The position [m] of `--sensor-origin x,y,z`, none when the flag was not given.
/// @throws InvalidConfig naming --sensor-origin for a wrong count, a non-number or a non-finite
///         one.
inline std::optional<Position3> parseSensorOriginFlag(const std::optional<std::string>& text) {
  if (!text) return std::nullopt;
  const auto v = parseNumberList(*text, 3, "--sensor-origin");
  return Position3(v[0], v[1], v[2]);
}

}  // namespace travex::tools
