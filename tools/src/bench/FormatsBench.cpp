// travex bench formats: points/s reading E57 (the real bunny scans, and 10⁶-point files in double
// and scaled-integer coordinates with colour) and LAS (a real sample, 10⁶ points of format 3),
// each against the same points read from a binary PCD by PCL (perception's PCD reader) in the
// same run, all through openCloud() as `travex map` reads them; RealSense .bag frames/s against
// a PCD of the same frame; the memory a 10⁷-point LAS file takes to stream; and the peak memory
// of the whole `travex map` run (a child process of this executable) on a 10⁸-point LAS against a
// child reading the same number of points from a binary PCD through PCL.
//
// The synthetic E57 files come from the tests' E57 writer (tests/perception/E57TestWriter.hpp,
// standard bit-packed CompressedVectors in ≤ 64 KiB packets), the LAS and PCD files are written
// here. Everything goes to a temporary folder removed at the end.

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "Bench.hpp"
#include "perception/E57TestWriter.hpp"  // tests/: the synthetic files the tests read too
#include "travex/core/Error.hpp"
#include "travex/core/Random.hpp"
#include "travex/perception/BagReader.hpp"
#include "travex/perception/CloudSource.hpp"

namespace travex::tools {
namespace {

namespace fs = std::filesystem;
using perception::ColoredCloud;

volatile std::size_t g_sink = 0;  ///< keeps the measured reads alive
constexpr std::size_t kChunk = std::size_t{1} << 16;

/// A folder under the system temp dir, removed on destruction.
struct Scratch {
  fs::path dir;
  Scratch() {
    std::random_device rd;
    dir = fs::temp_directory_path() / ("travex-bench-formats-" + std::to_string(rd()));
    fs::create_directories(dir);
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  [[nodiscard]] std::string file(const std::string& name) const { return (dir / name).string(); }
};

/// Reads a whole file through openCloud(); @return the points delivered.
std::size_t readAll(const std::string& path) {
  auto source = perception::openCloud(path);
  std::size_t n = 0;
  while (auto c = source->next(kChunk)) n += c->size();
  return n;
}

/// Every point of a file, concatenated (for writing the same points to PCD).
ColoredCloud collect(const std::string& path) {
  ColoredCloud all;
  auto source = perception::openCloud(path);
  bool colour = true;
  while (auto c = source->next(kChunk)) {
    colour = colour && c->hasColor();
    all.points.insert(all.points.end(), c->points.begin(), c->points.end());
    all.colors.insert(all.colors.end(), c->colors.begin(), c->colors.end());
    all.width = c->organized() ? c->width : 0;
    all.height += c->organized() ? c->height : 0;
  }
  if (!colour) all.colors.clear();
  if (all.width * all.height != static_cast<int>(all.size())) all.width = all.height = 0;
  return all;
}

/// Binary PCD v0.7 (x y z [rgb] as float), organized when the cloud is.
void writePcd(const std::string& path, const ColoredCloud& c) {
  std::ofstream out(path, std::ios::binary);
  const bool rgb = c.hasColor();
  const bool organized = c.width > 0 && c.height > 0;
  out << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z"
      << (rgb ? " rgb" : "") << "\nSIZE 4 4 4" << (rgb ? " 4" : "") << "\nTYPE F F F"
      << (rgb ? " F" : "") << "\nCOUNT 1 1 1" << (rgb ? " 1" : "") << "\nWIDTH "
      << (organized ? c.width : static_cast<int>(c.size())) << "\nHEIGHT "
      << (organized ? c.height : 1) << "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << c.size()
      << "\nDATA binary\n";
  std::vector<char> rec(rgb ? 16 : 12);
  for (std::size_t i = 0; i < c.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      const float v = static_cast<float>(c.points[i][a]);
      std::memcpy(rec.data() + 4 * a, &v, 4);
    }
    if (rgb) {
      const std::uint32_t p = (std::uint32_t{c.colors[i].r} << 16) |
                              (std::uint32_t{c.colors[i].g} << 8) | c.colors[i].b;
      std::memcpy(rec.data() + 12, &p, 4);
    }
    out.write(rec.data(), static_cast<std::streamsize>(rec.size()));
  }
}

/// A LAS 1.2 public header (227 bytes, no VLRs) for `n` records of point `format` and
/// `record_length` bytes, scale 1 mm, offset (x0, y0, z0) and the given bounds.
std::array<unsigned char, 227> las12Header(unsigned char format, std::uint16_t record_length,
                                           std::size_t n, double x0, double y0, double z0,
                                           double xmax, double ymax, double zmin, double zmax) {
  std::array<unsigned char, 227> h{};
  auto put = [&](std::size_t at, const auto& v) { std::memcpy(h.data() + at, &v, sizeof v); };
  std::memcpy(h.data(), "LASF", 4);
  h[24] = 1;
  h[25] = 2;
  put(94, std::uint16_t{227});
  put(96, std::uint32_t{227});
  h[104] = format;
  put(105, record_length);
  put(107, static_cast<std::uint32_t>(n));
  for (int a = 0; a < 3; ++a) put(131 + 8 * a, 0.001);
  put(155, x0);
  put(163, y0);
  put(171, z0);
  put(179, xmax);
  put(187, x0);
  put(195, ymax);
  put(203, y0);
  put(211, zmax);
  put(219, zmin);
  return h;
}

/// LAS 1.2, point format 3, written in blocks (so 10⁷ points need no 340 MB buffer).
void writeLas(const std::string& path, std::size_t n, std::uint64_t seed) {
  std::ofstream out(path, std::ios::binary);
  const double ox = 652000.0, oy = 5412000.0, oz = 200.0;
  const auto h = las12Header(3, 34, n, ox, oy, oz, ox + 2000.0, oy + 2000.0, oz, oz + 100.0);
  out.write(reinterpret_cast<const char*>(h.data()), h.size());
  auto rng = makeRng(seed, "bench-formats-las");
  std::vector<unsigned char> block(34 * 65536);
  for (std::size_t done = 0; done < n;) {
    const std::size_t m = std::min<std::size_t>(65536, n - done);
    std::memset(block.data(), 0, 34 * m);
    for (std::size_t i = 0; i < m; ++i) {
      unsigned char* r = block.data() + 34 * i;
      const std::int32_t xyz[3] = {static_cast<std::int32_t>(uniformIndex(rng, 2000000)),
                                   static_cast<std::int32_t>(uniformIndex(rng, 2000000)),
                                   static_cast<std::int32_t>(uniformIndex(rng, 100000))};
      std::memcpy(r, xyz, 12);
      const std::uint16_t rgb[3] = {static_cast<std::uint16_t>(uniformIndex(rng, 65536)),
                                    static_cast<std::uint16_t>(uniformIndex(rng, 65536)),
                                    static_cast<std::uint16_t>(uniformIndex(rng, 65536))};
      std::memcpy(r + 28, rgb, 6);
    }
    out.write(reinterpret_cast<const char*>(block.data()), static_cast<std::streamsize>(34 * m));
    done += m;
  }
}

/// An E57 scan of n random points in a 20 m box with 8-bit colour.
test::E57Scan e57Scan(std::size_t n, bool scaled, std::uint64_t seed) {
  auto rng = makeRng(seed, "bench-formats-e57");
  std::vector<double> x(n), y(n), z(n), r(n), g(n), b(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = 0.001 * static_cast<double>(uniformIndex(rng, 20000)) - 10.0;
    y[i] = 0.001 * static_cast<double>(uniformIndex(rng, 20000)) - 10.0;
    z[i] = 0.001 * static_cast<double>(uniformIndex(rng, 5000));
    r[i] = static_cast<double>(uniformIndex(rng, 256));
    g[i] = static_cast<double>(uniformIndex(rng, 256));
    b[i] = static_cast<double>(uniformIndex(rng, 256));
  }
  test::E57Scan s;
  s.name = scaled ? "scaled" : "double";
  s.translation = Eigen::Vector3d(100.0, 200.0, 1.0);
  using F = test::E57Field;
  if (scaled) {
    // int32 range at 0.1 mm, as scanners export.
    const std::int64_t lo = -2147483647 - 1, hi = 2147483647;
    s.fields = {F::scaled("cartesianX", lo, hi, 1e-4, 0.0, x),
                F::scaled("cartesianY", lo, hi, 1e-4, 0.0, y),
                F::scaled("cartesianZ", lo, hi, 1e-4, 0.0, z)};
  } else {
    s.fields = {F::float64("cartesianX", x), F::float64("cartesianY", y),
                F::float64("cartesianZ", z)};
  }
  s.fields.push_back(F::integer("colorRed", 0, 255, r));
  s.fields.push_back(F::integer("colorGreen", 0, 255, g));
  s.fields.push_back(F::integer("colorBlue", 0, 255, b));
  return s;
}

/// Current resident set size [bytes] (/proc/self/statm).
std::size_t residentBytes() {
  std::ifstream in("/proc/self/statm");
  std::size_t pages = 0, resident = 0;
  in >> pages >> resident;
  return resident * static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
}

/// Peak resident memory and wall time of a child process.
struct ChildUsage {
  bool ok = false;        ///< exited with code 0
  double peak_mb = 0.0;   ///< ru_maxrss [MB] (10⁶ bytes)
  double seconds = 0.0;   ///< [s] wall time from fork to exit
  double start_mb = 0.0;  ///< fork: the parent's resident memory at the fork [MB]
};

ChildUsage waitChild(pid_t pid, std::chrono::steady_clock::time_point t0) {
  ChildUsage u;
  int status = 0;
  struct rusage ru {};
  while (::wait4(pid, &status, 0, &ru) < 0)
    if (errno != EINTR) return u;
  u.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  u.ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  u.peak_mb = static_cast<double>(ru.ru_maxrss) * 1024.0 / 1e6;  // Linux: ru_maxrss in KiB
  return u;
}

/// Runs this executable (/proc/self/exe) with `args` in a fresh process; stdout and stderr go to
/// `log`. Its ru_maxrss is the peak memory of that run alone.
ChildUsage runSelf(const std::vector<std::string>& args, const std::string& log) {
  const std::string exe = fs::read_symlink("/proc/self/exe").string();
  std::vector<std::string> argv_s{exe};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid < 0) return {};
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
    }
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  return waitChild(pid, t0);
}

/// Runs `fn` in a forked child (call it while this process is small and single-threaded). The
/// child's ru_maxrss counts the anonymous pages it shares with the parent but not, until it touches
/// them, the parent's file-backed pages (Linux copies no page-table entries for those at fork), so
/// it can stay below the parent's resident size, reported as start_mb.
ChildUsage runForked(const std::function<void()>& fn) {
  const std::size_t start = residentBytes();
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid < 0) return {};
  if (pid == 0) {
    try {
      fn();
    } catch (...) {
      ::_exit(1);
    }
    ::_exit(0);
  }
  ChildUsage u = waitChild(pid, t0);
  u.start_mb = static_cast<double>(start) / 1e6;
  return u;
}

/// The terrain of the `travex map` memory case: 100 m × 100 m, z = 1.5 sin(x/7) cos(y/11) +
/// 0.003 x [m], georeferenced at (652000, 5412000, 200) as aerial LiDAR is.
constexpr double kTerrainX0 = 652000.0, kTerrainY0 = 5412000.0, kTerrainZ0 = 200.0;
constexpr double kTerrainSize = 100.0;

/// Writes the same n random terrain points as LAS 1.2 point format 2 (26-byte records: xyz at
/// 1 mm, 16-bit rgb) and as a binary PCD (float x y z rgb, relative to the LAS offset so float
/// keeps the millimetres), in one pass of 2¹⁶-point blocks.
void writeTerrain(const std::string& las, const std::string& pcd, std::size_t n,
                  std::uint64_t seed) {
  std::ofstream lo(las, std::ios::binary), po(pcd, std::ios::binary);
  const auto h =
      las12Header(2, 26, n, kTerrainX0, kTerrainY0, kTerrainZ0, kTerrainX0 + kTerrainSize,
                  kTerrainY0 + kTerrainSize, kTerrainZ0 - 2.0, kTerrainZ0 + 2.0);
  lo.write(reinterpret_cast<const char*>(h.data()), h.size());
  po << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 "
        "4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH "
     << n << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << n << "\nDATA binary\n";
  auto rng = makeRng(seed, "bench-formats-terrain");
  const std::size_t block = 65536;
  std::vector<unsigned char> lb(26 * block), pb(16 * block);
  for (std::size_t done = 0; done < n;) {
    const std::size_t m = std::min(block, n - done);
    std::memset(lb.data(), 0, 26 * m);
    for (std::size_t i = 0; i < m; ++i) {
      const auto ix = static_cast<std::int32_t>(uniformIndex(rng, 100000));  // [mm]
      const auto iy = static_cast<std::int32_t>(uniformIndex(rng, 100000));
      const double x = 0.001 * ix, y = 0.001 * iy;
      const double z = 1.5 * std::sin(x / 7.0) * std::cos(y / 11.0) + 0.003 * x;
      const auto iz = static_cast<std::int32_t>(std::lround(1000.0 * z));
      const bool grass = z < 0.5;
      const std::uint8_t rgb8[3] = {static_cast<std::uint8_t>(grass ? 60 : 140),
                                    static_cast<std::uint8_t>(grass ? 150 : 130),
                                    static_cast<std::uint8_t>(grass ? 50 : 120)};
      unsigned char* r = lb.data() + 26 * i;
      const std::int32_t xyz[3] = {ix, iy, iz};
      std::memcpy(r, xyz, 12);
      const std::uint16_t rgb16[3] = {static_cast<std::uint16_t>(rgb8[0] * 257),
                                      static_cast<std::uint16_t>(rgb8[1] * 257),
                                      static_cast<std::uint16_t>(rgb8[2] * 257)};
      std::memcpy(r + 20, rgb16, 6);
      unsigned char* q = pb.data() + 16 * i;
      const float f[3] = {static_cast<float>(x), static_cast<float>(y),
                          static_cast<float>(0.001 * iz)};
      std::memcpy(q, f, 12);
      const std::uint32_t packed =
          (std::uint32_t{rgb8[0]} << 16) | (std::uint32_t{rgb8[1]} << 8) | rgb8[2];
      std::memcpy(q + 12, &packed, 4);
    }
    lo.write(reinterpret_cast<const char*>(lb.data()), static_cast<std::streamsize>(26 * m));
    po.write(reinterpret_cast<const char*>(pb.data()), static_cast<std::streamsize>(16 * m));
    done += m;
  }
  lo.close();
  po.close();
  if (!lo || !po) throw InvalidInput(las + ": cannot write the benchmark's terrain files");
}

/// Peak memory of `travex map` on an n-point LAS against reading the same points from PCD.
/// n: TRAVEX_BENCH_MAP_POINTS, else 10⁶ with --quick, else 10⁸.
std::vector<BenchResult> mapMemoryRows(const BenchContext& ctx, const Scratch& tmp) {
  std::size_t n = ctx.quick ? 1'000'000 : 100'000'000;
  if (const char* env = std::getenv("TRAVEX_BENCH_MAP_POINTS")) {
    char* end = nullptr;
    const unsigned long long v = std::strtoull(env, &end, 10);
    if (*env == '\0' || *end != '\0' || *env == '-' || v == 0)
      throw InvalidConfig(std::string("TRAVEX_BENCH_MAP_POINTS: '") + env +
                          "' is not a positive point count");
    n = static_cast<std::size_t>(v);
  }
  const std::string las = tmp.file("terrain.las"), pcd = tmp.file("terrain.pcd");
  writeTerrain(las, pcd, n, 4);
  const double las_mb = static_cast<double>(fs::file_size(las)) / 1e6;
  const double pcd_mb = static_cast<double>(fs::file_size(pcd)) / 1e6;
  std::vector<BenchResult> rows;

  // Baseline first, while this process is small: PCL reads the PCD (perception's reader, the
  // one `travex map` uses for .pcd), every chunk delivered.
  const ChildUsage read_pcd = runForked([&] {
    if (readAll(pcd) != n) ::_exit(3);
  });

  // The whole `travex map` run on the LAS, in a fresh process: 0.5 m cells over the 100 m
  // terrain (a 200 × 200 grid, so the figure is the point pipeline's, not the map's), rays from
  // 30 m above the centre (LAS records no sensor position).
  const std::string out = tmp.file("map-las"), log = tmp.file("map-las.log");
  const std::string origin = std::to_string(kTerrainX0 + 50.0) + "," +
                             std::to_string(kTerrainY0 + 50.0) + "," +
                             std::to_string(kTerrainZ0 + 30.0);
  const ChildUsage map_las =
      runSelf({"map", las, "--cell-size", "0.5", "--sensor-origin", origin, "--out", out}, log);
  std::size_t mapped = 0;
  if (map_las.ok) {
    std::ifstream in(fs::path(out) / "summary.json");
    mapped = nlohmann::json::parse(in).value("points_in", std::size_t{0});
  }
  if (!map_las.ok || mapped != n) {
    std::ifstream in(log);
    std::string first;
    std::getline(in, first);
    throw InvalidInput(las + ": the benchmark's `travex map` run failed: " + first);
  }
  if (!read_pcd.ok) throw InvalidInput(pcd + ": the benchmark's PCD read failed");
  fs::remove(las);

  auto count = [](std::size_t v) {
    const int e = static_cast<int>(std::lround(std::log10(static_cast<double>(v))));
    return std::pow(10.0, e) == static_cast<double>(v) ? "10^" + std::to_string(e)
                                                       : std::to_string(v);
  };
  BenchResult r;
  r.case_name = "travex map, LAS 1.2 format 2, " + count(n) + " points (" +
                std::to_string(static_cast<long>(std::lround(las_mb))) +
                " MB): peak resident memory";
  r.value = map_las.peak_mb;
  r.unit = "MB";
  r.baseline_case = "PCL reading the same " + count(n) + " points from a binary PCD (" +
                    std::to_string(static_cast<long>(std::lround(pcd_mb))) + " MB)";
  r.baseline_value = read_pcd.peak_mb;
  std::ostringstream note;
  note.precision(3);
  note << "map " << map_las.seconds << " s wall; PCD read " << read_pcd.seconds
       << " s wall in a fork of a " << read_pcd.start_mb << " MB parent";
  r.note = note.str();
  rows.push_back(r);
  return rows;
}

/// One row: points/s of reading `path` against reading `pcd` (the same points) by PCL.
BenchResult versusPcd(const std::string& label, const std::string& path, const std::string& pcd,
                      std::size_t points, double min_time) {
  const double t = measureSeconds(
      label, [&] { g_sink = g_sink + readAll(path); }, min_time);
  const double tp = measureSeconds(
      label + " pcd", [&] { g_sink = g_sink + readAll(pcd); }, min_time);
  BenchResult r;
  r.case_name = label;
  r.value = static_cast<double>(points) / t;
  r.unit = "points/s";
  r.baseline_case = "PCD (binary, PCL) of the same " + std::to_string(points) + " points";
  r.baseline_value = static_cast<double>(points) / tp;
  r.note = std::to_string(fs::file_size(path)) + " bytes vs " + std::to_string(fs::file_size(pcd)) +
           " bytes of PCD";
  return r;
}

std::vector<BenchResult> runFormatsBench(const BenchContext& ctx) {
  const double min_time = ctx.quick ? 0.2 : 1.0;
  const std::size_t n = ctx.quick ? 200000 : 1000000;
  Scratch tmp;
  // Peak memory of whole runs first, while this process is small (the fork inherits it).
  std::vector<BenchResult> rows = mapMemoryRows(ctx, tmp);

  // Streaming memory first (a fresh heap): a 10⁷-point LAS (340 MB) read through openCloud()
  // in chunks of 2¹⁶ and 2²⁰ points; the growth follows the chunk, not the file.
  if (!ctx.quick) {
    const std::size_t big = 10'000'000;
    const std::string path = tmp.file("big.las");
    writeLas(path, big, 3);
    for (std::size_t chunk : {std::size_t{1} << 16, std::size_t{1} << 20}) {
      const std::size_t before = residentBytes();
      std::size_t peak = before, points = 0;
      auto source = perception::openCloud(path);
      while (auto c = source->next(chunk)) {
        points += c->size();
        peak = std::max(peak, residentBytes());
      }
      g_sink = g_sink + points;
      BenchResult r;
      r.case_name = "LAS stream 10^7 points, 2^" +
                    std::to_string(chunk == (std::size_t{1} << 16) ? 16 : 20) +
                    "-point chunks: resident memory growth";
      r.value = static_cast<double>(peak - before) / 1e6;
      r.unit = "MB";
      r.baseline_case = "file size";
      r.baseline_value = static_cast<double>(fs::file_size(path)) / 1e6;
      r.note = std::to_string(points) + " points read";
      rows.push_back(r);
    }
    fs::remove(path);
  }
  // Real E57 samples (libE57 reference bunny: 30 571 points, double and scaled int32).
  for (const char* name : {"bunnyDouble.e57", "bunnyInt32.e57"}) {
    const std::string path = ctx.shared_data + "/e57_samples/" + name;
    if (!fs::exists(path)) continue;
    const ColoredCloud c = collect(path);
    const std::string pcd = tmp.file(std::string(name) + ".pcd");
    writePcd(pcd, c);
    rows.push_back(versusPcd(std::string("E57 ") + name, path, pcd, c.size(), min_time));
  }
  // Synthetic E57, 10⁶ points with colour: double and scaled-integer coordinates.
  for (bool scaled : {false, true}) {
    const std::string path = tmp.file(scaled ? "scaled.e57" : "double.e57");
    test::E57WriteOptions wo;
    wo.max_stream_bytes_per_packet = 10000;  // six streams fit a 64 KiB packet
    test::writeE57(path, {e57Scan(n, scaled, 1)}, wo);
    const ColoredCloud c = collect(path);
    const std::string pcd = path + ".pcd";
    writePcd(pcd, c);
    rows.push_back(versusPcd(std::string("E57 ") + (scaled ? "scaled int32" : "double") +
                                 " xyz + rgb, " + std::to_string(n) + " points",
                             path, pcd, c.size(), min_time));
  }
  // LAS: a real sample and 10⁶ points of format 3.
  {
    const std::string sample = ctx.shared_data + "/las_samples/sample_c.las";
    if (fs::exists(sample)) {
      const ColoredCloud c = collect(sample);
      const std::string pcd = tmp.file("sample_c.pcd");
      writePcd(pcd, c);
      rows.push_back(versusPcd("LAS sample_c.las", sample, pcd, c.size(), min_time));
    }
    const std::string path = tmp.file("synthetic.las");
    writeLas(path, n, 2);
    const ColoredCloud c = collect(path);
    const std::string pcd = tmp.file("synthetic.las.pcd");
    writePcd(pcd, c);
    rows.push_back(versusPcd("LAS 1.2 format 3, " + std::to_string(n) + " points", path, pcd,
                             c.size(), min_time));
  }
  // RealSense .bag: frames/s (depth deprojection + colour alignment) against a PCD of a frame.
  {
    const std::string bag = ctx.shared_data + "/realsense_bag/single_depth_color_640x480.bag";
    if (fs::exists(bag)) {
      perception::BagReader::Options first;
      first.end_frame = 1;
      perception::BagReader reader(bag, first);
      ColoredCloud frame;
      while (auto c = reader.next(std::size_t{1} << 20)) {
        frame.points.insert(frame.points.end(), c->points.begin(), c->points.end());
        frame.colors.insert(frame.colors.end(), c->colors.begin(), c->colors.end());
      }
      frame.width = 640;
      frame.height = 480;
      const std::string pcd = tmp.file("frame.pcd");
      writePcd(pcd, frame);
      const double t = measureSeconds(
          "bag", [&] { g_sink = g_sink + readAll(bag); }, min_time);
      const double tp = measureSeconds(
          "bag pcd", [&] { g_sink = g_sink + readAll(pcd); }, min_time);
      BenchResult r;
      r.case_name = "RealSense .bag 640x480 depth+colour, 2 frames";
      r.value = 2.0 / t;
      r.unit = "frames/s";
      r.baseline_case = "PCD (binary, PCL) of one such frame, organized";
      r.baseline_value = 1.0 / tp;
      r.note = "includes opening the bag and its index each time";
      rows.push_back(r);
    }
  }
  return rows;
}

}  // namespace
}  // namespace travex::tools

TRAVEX_REGISTER_BENCH(
    Formats, "formats",
    "E57/LAS points/s and RealSense .bag frames/s vs the same points as PCD (PCL)",
    ::travex::tools::runFormatsBench)
