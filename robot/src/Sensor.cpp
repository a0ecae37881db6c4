#include "travex/robot/Sensor.hpp"

#include <cmath>

#include "travex/robot/RgbdCamera.hpp"
#include "travex/robot/RingSensor.hpp"

namespace travex::robot {

Sensor::Sensor(std::shared_ptr<const World> world, std::shared_ptr<const TerrainScene> scene,
               std::uint64_t seed)
    : world_(std::move(world)), scene_(std::move(scene)), rng_(makeRng(seed, "sensor")) {}

Position3 Sensor::origin(const Pose2& robot_pose) const {
  const double ground = world_->elevationAt(robot_pose.position).value_or(0.0);
  return Position3(robot_pose.position.x(), robot_pose.position.y(),
                   ground + world_->sensor().mount_height);
}

namespace {
inline std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
/// xoshiro256** (Blackman & Vigna): fast, portable, 2^256 − 1 period.
inline std::uint64_t nextXoshiro(std::uint64_t (&s)[4]) {
  const std::uint64_t result = rotl(s[1] * 5, 7) * 9, t = s[1] << 17;
  s[2] ^= s[0];
  s[3] ^= s[1];
  s[1] ^= s[2];
  s[0] ^= s[3];
  s[2] ^= t;
  s[3] = rotl(s[3], 45);
  return result;
}
}  // namespace

void Sensor::beginFrame() {
  std::uint64_t seed = rng_();
  for (auto& w : frame_state_) w = seed = splitMix64(seed);
}

namespace {
/// Marsaglia & Tsang's ziggurat (2000) with 128 layers, tables in double precision. Exact
/// N(0, 1); about 99% of draws take one generator call and one multiplication.
struct Ziggurat {
  static constexpr double kR = 3.442619855899;  // start of the tail
  std::uint32_t kn[128];
  double wn[128], fn[128];
  Ziggurat() {
    const double m1 = 2147483648.0, vn = 9.91256303526217e-3;
    double dn = kR, tn = dn;
    const double q = vn / std::exp(-0.5 * dn * dn);
    kn[0] = static_cast<std::uint32_t>((dn / q) * m1);
    kn[1] = 0;
    wn[0] = q / m1;
    wn[127] = dn / m1;
    fn[0] = 1.0;
    fn[127] = std::exp(-0.5 * dn * dn);
    for (int i = 126; i >= 1; --i) {
      dn = std::sqrt(-2.0 * std::log(vn / dn + std::exp(-0.5 * dn * dn)));
      kn[i + 1] = static_cast<std::uint32_t>((dn / tn) * m1);
      tn = dn;
      fn[i] = std::exp(-0.5 * dn * dn);
      wn[i] = dn / m1;
    }
  }
};
}  // namespace

double Sensor::normal() {
  static const Ziggurat z;
  auto open01 = [&] {  // uniform in (0, 1)
    return (static_cast<double>(nextXoshiro(frame_state_) >> 11) + 0.5) *
           (1.0 / 9007199254740992.0);
  };
  for (;;) {
    const std::uint64_t r = nextXoshiro(frame_state_);
    const auto hz = static_cast<std::int32_t>(static_cast<std::uint32_t>(r >> 32));
    const unsigned iz = static_cast<unsigned>(r & 127u);  // layer from other bits than the value
    const std::uint32_t ahz = hz < 0 ? static_cast<std::uint32_t>(-static_cast<std::int64_t>(hz))
                                     : static_cast<std::uint32_t>(hz);
    if (ahz < z.kn[iz]) return hz * z.wn[iz];  // inside the layer's rectangle
    if (iz == 0) {                             // the tail beyond kR
      double x, y;
      do {
        x = -std::log(open01()) / Ziggurat::kR;
        y = -std::log(open01());
      } while (y + y < x * x);
      return hz > 0 ? Ziggurat::kR + x : -Ziggurat::kR - x;
    }
    const double x = hz * z.wn[iz];  // the wedge
    if (z.fn[iz] + open01() * (z.fn[iz - 1] - z.fn[iz]) < std::exp(-0.5 * x * x)) return x;
  }
}

double Sensor::noiseFactor(double depth) {
  const auto& noise = world_->sensor().depth_noise;
  if (!noise || depth <= 0.0) return 1.0;
  const double noisy = depth + noise->sigma(depth) * normal();
  // A draw that would put the point behind the sensor (far tail at tiny depths) is clamped.
  return std::max(noisy, 1e-3) / depth;
}

std::unique_ptr<Sensor> makeSensor(std::shared_ptr<const World> world, std::uint64_t seed,
                                   std::shared_ptr<const TerrainScene> scene, int camera_stride) {
  if (!scene) scene = std::make_shared<const TerrainScene>(*world);
  if (world->sensor().type == SensorType::Pinhole)
    return std::make_unique<RgbdCamera>(std::move(world), std::move(scene), seed, camera_stride);
  return std::make_unique<RingSensor>(std::move(world), std::move(scene), seed);
}

}  // namespace travex::robot
