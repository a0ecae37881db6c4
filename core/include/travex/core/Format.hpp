#pragma once
// Numbers in messages: the shortest form a person reads ("1", "0.25", "2e+07"), not
// std::to_string's fixed six decimals ("1.000000").

#include <iomanip>
#include <sstream>
#include <string>

namespace travex {

/// `v` with at most `precision` significant digits (default stream formatting), e.g. 1 → "1",
/// 0.1 → "0.1", 2e7 → "2e+07".
inline std::string formatNumber(double v, int precision = 6) {
  std::ostringstream s;
  s << std::setprecision(precision) << v;
  return s.str();
}

}  // namespace travex
