#pragma once
// A minimal ASTM E57 writer for tests: scans with Float, Integer and ScaledInteger fields,
// bit-packed bytestreams split over several small data packets (so records straddle packets),
// 1024-byte pages with big-endian CRC-32C. Written independently of the reader from E2807's
// layout so the tests cover paths no sample file has (spherical coordinates, grid indices,
// invalid states, odd bit widths, rotations).

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "travex/perception/Crc32c.hpp"

namespace travex::test {

struct E57Field {
  enum class Kind { Float32, Float64, Integer, ScaledInteger };
  std::string name;
  Kind kind = Kind::Float64;
  std::int64_t minimum = 0, maximum = 0;  ///< integers: the stored range
  double scale = 1.0, offset = 0.0;       ///< ScaledInteger
  std::vector<double> values;             ///< the value of every record (scaled for ScaledInteger)

  static E57Field float64(std::string n, std::vector<double> v) {
    return {std::move(n), Kind::Float64, 0, 0, 1.0, 0.0, std::move(v)};
  }
  static E57Field float32(std::string n, std::vector<double> v) {
    return {std::move(n), Kind::Float32, 0, 0, 1.0, 0.0, std::move(v)};
  }
  static E57Field integer(std::string n, std::int64_t lo, std::int64_t hi, std::vector<double> v) {
    return {std::move(n), Kind::Integer, lo, hi, 1.0, 0.0, std::move(v)};
  }
  static E57Field scaled(std::string n, std::int64_t lo, std::int64_t hi, double scale,
                         double offset, std::vector<double> v) {
    return {std::move(n), Kind::ScaledInteger, lo, hi, scale, offset, std::move(v)};
  }

  [[nodiscard]] unsigned bits() const {
    switch (kind) {
      case Kind::Float32:
        return 32;
      case Kind::Float64:
        return 64;
      default: {
        const std::uint64_t span =
            static_cast<std::uint64_t>(maximum) - static_cast<std::uint64_t>(minimum);
        return span == 0 ? 0u : 64u - static_cast<unsigned>(__builtin_clzll(span));
      }
    }
  }
  /// The raw unsigned record value written to the bytestream.
  [[nodiscard]] std::uint64_t raw(std::size_t i) const {
    switch (kind) {
      case Kind::Float32: {
        const float f = static_cast<float>(values[i]);
        std::uint32_t u;
        std::memcpy(&u, &f, 4);
        return u;
      }
      case Kind::Float64: {
        std::uint64_t u;
        std::memcpy(&u, &values[i], 8);
        return u;
      }
      case Kind::Integer:
        return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::llround(values[i]))) -
               static_cast<std::uint64_t>(minimum);
      case Kind::ScaledInteger:
        return static_cast<std::uint64_t>(std::llround((values[i] - offset) / scale)) -
               static_cast<std::uint64_t>(minimum);
    }
    return 0;
  }
  [[nodiscard]] std::string xml() const {
    std::ostringstream s;
    s.precision(17);
    s << "<" << name;
    switch (kind) {
      case Kind::Float32:
        s << " type=\"Float\" precision=\"single\"";
        break;
      case Kind::Float64:
        s << " type=\"Float\"";
        break;
      case Kind::Integer:
        s << " type=\"Integer\" minimum=\"" << minimum << "\" maximum=\"" << maximum << "\"";
        break;
      case Kind::ScaledInteger:
        s << " type=\"ScaledInteger\" minimum=\"" << minimum << "\" maximum=\"" << maximum
          << "\" scale=\"" << scale << "\" offset=\"" << offset << "\"";
        break;
    }
    s << "/>";
    return s.str();
  }
};

struct E57Scan {
  std::string name = "scan";
  std::optional<Eigen::Quaterniond> rotation;  ///< pose/rotation (w, x, y, z), if any
  std::optional<Eigen::Vector3d> translation;  ///< pose/translation, if any
  std::vector<E57Field> fields;                ///< same number of values each
  std::string extra_xml;                       ///< e.g. <colorLimits>…</colorLimits>
  [[nodiscard]] std::size_t records() const { return fields.empty() ? 0 : fields[0].values.size(); }
};

struct E57WriteOptions {
  std::size_t max_stream_bytes_per_packet = 40;  ///< small: records straddle packets
  std::size_t images = 0;                        ///< empty images2D children to list
};

/// Writes `scans` to `path` as an E57 file. Returns the file's bytes as well.
inline std::vector<unsigned char> writeE57(const std::string& path,
                                           const std::vector<E57Scan>& scans,
                                           const E57WriteOptions& opt = {}) {
  std::vector<unsigned char> logical(48, 0);  // header, filled in at the end
  auto physicalOf = [](std::uint64_t l) { return (l / 1020) * 1024 + l % 1020; };
  auto put = [&](const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    logical.insert(logical.end(), b, b + n);
  };
  auto put16 = [&](std::uint16_t v) { put(&v, 2); };
  auto pad4 = [&]() {
    while (logical.size() % 4) logical.push_back(0);
  };

  std::vector<std::uint64_t> section_offsets;
  for (const E57Scan& scan : scans) {
    pad4();
    const std::size_t section_start = logical.size();
    section_offsets.push_back(physicalOf(section_start));
    // Bit-pack every field into its own bytestream (LSB first).
    std::vector<std::vector<unsigned char>> streams;
    for (const E57Field& f : scan.fields) {
      std::vector<unsigned char> bytes;
      const unsigned bits = f.bits();
      unsigned cur = 0;   // the byte being filled
      unsigned used = 0;  // its bits already set
      for (std::size_t i = 0; i < f.values.size(); ++i) {
        std::uint64_t v = f.raw(i);
        for (unsigned left = bits; left > 0;) {
          const unsigned take = std::min(left, 8u - used);
          cur |= static_cast<unsigned>(v & ((1u << take) - 1u)) << used;
          v >>= take;
          left -= take;
          used += take;
          if (used == 8) {
            bytes.push_back(static_cast<unsigned char>(cur));
            cur = 0;
            used = 0;
          }
        }
      }
      if (used > 0) bytes.push_back(static_cast<unsigned char>(cur));
      streams.push_back(std::move(bytes));
    }
    const std::size_t header_at = logical.size();
    logical.resize(logical.size() + 32, 0);
    const std::size_t data_start = logical.size();
    std::vector<std::size_t> sent(streams.size(), 0);
    auto pending = [&]() {
      for (std::size_t s = 0; s < streams.size(); ++s)
        if (sent[s] < streams[s].size()) return true;
      return false;
    };
    while (pending()) {
      const std::size_t packet_start = logical.size();
      std::vector<std::uint16_t> lens(streams.size());
      for (std::size_t s = 0; s < streams.size(); ++s)
        lens[s] = static_cast<std::uint16_t>(
            std::min(opt.max_stream_bytes_per_packet, streams[s].size() - sent[s]));
      logical.push_back(1);  // data packet
      logical.push_back(0);
      put16(0);  // length, patched below
      put16(static_cast<std::uint16_t>(streams.size()));
      for (auto l : lens) put16(l);
      for (std::size_t s = 0; s < streams.size(); ++s) {
        put(streams[s].data() + sent[s], lens[s]);
        sent[s] += lens[s];
      }
      pad4();
      const auto length_minus_1 = static_cast<std::uint16_t>(logical.size() - packet_start - 1);
      std::memcpy(&logical[packet_start + 2], &length_minus_1, 2);
    }
    const std::uint64_t section_length = logical.size() - section_start;
    logical[header_at] = 1;  // CompressedVector section
    const std::uint64_t data_phys = physicalOf(data_start);
    const std::uint64_t zero = 0;
    std::memcpy(&logical[header_at + 8], &section_length, 8);
    std::memcpy(&logical[header_at + 16], &data_phys, 8);
    std::memcpy(&logical[header_at + 24], &zero, 8);
  }

  std::ostringstream x;
  x.precision(17);
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<e57Root type=\"Structure\" xmlns=\"http://www.astm.org/COMMIT/E57/2010-e57-v1.0\" "
       "xmlns:ext=\"http://example.org/ext\">\n"
    << "<formatName type=\"String\"><![CDATA[ASTM E57 3D Imaging Data File]]></formatName>\n"
    << "<versionMajor type=\"Integer\">1</versionMajor><versionMinor type=\"Integer\"/>\n"
    << "<data3D type=\"Vector\" allowHeterogeneousChildren=\"1\">\n";
  for (std::size_t k = 0; k < scans.size(); ++k) {
    const E57Scan& s = scans[k];
    x << "<vectorChild type=\"Structure\"><name type=\"String\"><![CDATA[" << s.name
      << "]]></name>\n";
    if (s.rotation || s.translation) {
      x << "<pose type=\"Structure\">";
      if (s.rotation)
        x << "<rotation type=\"Structure\"><w type=\"Float\">" << s.rotation->w()
          << "</w><x type=\"Float\">" << s.rotation->x() << "</x><y type=\"Float\">"
          << s.rotation->y() << "</y><z type=\"Float\">" << s.rotation->z() << "</z></rotation>";
      if (s.translation)
        x << "<translation type=\"Structure\"><x type=\"Float\">" << s.translation->x()
          << "</x><y type=\"Float\">" << s.translation->y() << "</y><z type=\"Float\">"
          << s.translation->z() << "</z></translation>";
      x << "</pose>\n";
    }
    x << s.extra_xml << "\n";
    x << "<points type=\"CompressedVector\" fileOffset=\"" << section_offsets[k]
      << "\" recordCount=\"" << s.records() << "\"><prototype type=\"Structure\">";
    for (const E57Field& f : s.fields) {
      // "a/b" names a leaf inside a nested Structure.
      const auto slash = f.name.find('/');
      if (slash == std::string::npos) {
        x << f.xml();
      } else {
        E57Field leaf = f;
        leaf.name = f.name.substr(slash + 1);
        x << "<" << f.name.substr(0, slash) << " type=\"Structure\">" << leaf.xml() << "</"
          << f.name.substr(0, slash) << ">";
      }
    }
    x << "</prototype><codecs type=\"Vector\" allowHeterogeneousChildren=\"1\"/></points>"
      << "</vectorChild>\n";
  }
  x << "</data3D>\n<images2D type=\"Vector\" allowHeterogeneousChildren=\"1\">";
  for (std::size_t i = 0; i < opt.images; ++i)
    x << "<vectorChild type=\"Structure\"><name type=\"String\">image</name></vectorChild>";
  x << "</images2D>\n</e57Root>\n";
  const std::string xml = x.str();
  pad4();
  const std::uint64_t xml_phys = physicalOf(logical.size());
  put(xml.data(), xml.size());

  const std::size_t pages = (logical.size() + 1019) / 1020;
  const std::uint64_t file_length = pages * 1024;
  const std::uint32_t major = 1, minor = 0;
  const std::uint64_t xml_length = xml.size(), page_size = 1024;
  std::memcpy(&logical[0], "ASTM-E57", 8);
  std::memcpy(&logical[8], &major, 4);
  std::memcpy(&logical[12], &minor, 4);
  std::memcpy(&logical[16], &file_length, 8);
  std::memcpy(&logical[24], &xml_phys, 8);
  std::memcpy(&logical[32], &xml_length, 8);
  std::memcpy(&logical[40], &page_size, 8);
  logical.resize(pages * 1020, 0);

  std::vector<unsigned char> file(file_length, 0);
  for (std::size_t p = 0; p < pages; ++p) {
    std::memcpy(&file[p * 1024], &logical[p * 1020], 1020);
    const std::uint32_t crc = perception::crc32c(&file[p * 1024], 1020);
    file[p * 1024 + 1020] = static_cast<unsigned char>(crc >> 24);
    file[p * 1024 + 1021] = static_cast<unsigned char>(crc >> 16);
    file[p * 1024 + 1022] = static_cast<unsigned char>(crc >> 8);
    file[p * 1024 + 1023] = static_cast<unsigned char>(crc);
  }
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(file.data()), static_cast<std::streamsize>(file.size()));
  return file;
}

}  // namespace travex::test
