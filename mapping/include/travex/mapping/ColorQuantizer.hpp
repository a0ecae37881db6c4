#pragma once
// The nine colour prototypes of the terrain appearance descriptor ta(ν) (paper Section 4.2,
// Figure 5B: "the color space is shrunk to nine different colors, defined by color prototypes").
// The paper's prototype list is not available, so travex chooses its own
// (docs/decisions/mapping.md):
//
//   bin  name        prototype sRGB    terrains it is meant to collect
//   0    dark        ( 55,  55,  55)   asphalt, dark paving, shadow, black (0,0,0 lands here)
//   1    white       (230, 230, 230)   snow, white paint, white (255,255,255 lands here)
//   2    gray        (135, 135, 132)   gray pavement, concrete, gravel
//   3    red         (165,  60,  50)   red pavement, brick, red paint
//   4    dark brown  ( 85,  62,  45)   dark soil, mud, bark
//   5    tan         (195, 170, 125)   sand, dry dirt
//   6    straw       (125, 110,  65)   brown (dry) turf, straw, dead grass
//   7    green       ( 85, 140,  55)   green turf, lawn
//   8    dark green  ( 45,  75,  35)   foliage, shrubs, dark grass
//
// A colour goes to the nearest prototype in CIELAB (D65) with the lightness difference weighted by
// 0.5: hue and chroma are more stable properties of a terrain than its brightness, which changes
// with illumination (sun, shadow, glossy floors) — so gray pavement in shadow stays gray rather
// than turning "brown", and a neutral dark surface is not attracted to dark brown.
// Gray pavement, red pavement, green turf and brown turf fall into four different bins, and so do
// sand, gravel, snow, dark soil and foliage (tests/mapping/ColorQuantizerTest.cpp).

#include <array>

#include "travex/core/Types.hpp"

namespace travex::mapping {

using travex::kDescriptorBins;  ///< |ta(ν)| (core/Types.hpp)

/// Nearest-prototype colour quantizer (stateless; thread-safe).
/// Complexity: one sRGB → CIELAB conversion (table lookups and three cube roots) and nine
/// distances per call.
class ColorQuantizer {
 public:
  /// @return the bin 0..8 of `c` (never fails: every colour has a nearest prototype).
  [[nodiscard]] static int quantize(const Rgb8& c);
  /// The prototype colour of `bin` (0..8), for renderings; black for an out-of-range bin.
  [[nodiscard]] static Rgb8 prototypeColor(int bin);
  /// Short name of `bin` ("gray", "red", ...), "?" when out of range.
  [[nodiscard]] static const char* prototypeName(int bin);
  /// CIELAB (D65, L* in 0..100) of an sRGB colour.
  [[nodiscard]] static std::array<float, 3> toLab(const Rgb8& c);
};

}  // namespace travex::mapping
