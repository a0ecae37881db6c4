#include "travex/mapping/GridIO.hpp"

#include <cpl_conv.h>
#include <cpl_error.h>
#include <gdal_frmts.h>
#include <gdal_priv.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <limits>
#include <mutex>
#include <set>

#include "travex/core/AtomicFile.hpp"
#include "travex/core/Error.hpp"
#include "travex/core/Yaml.hpp"

namespace travex::mapping {

namespace fs = std::filesystem;

namespace {

void registerGdal() {
  static std::once_flag once;
  std::call_once(once, [] { GDALRegister_GTiff(); });
}

/// Silences GDAL's stderr output for its scope; the last error message is kept for ours.
struct QuietGdal {
  QuietGdal() {
    CPLPushErrorHandler(CPLQuietErrorHandler);
    CPLErrorReset();
  }
  ~QuietGdal() { CPLPopErrorHandler(); }
  static std::string last() {
    const char* m = CPLGetLastErrorMsg();
    return m && *m ? std::string(" (") + m + ")" : std::string();
  }
};

struct GdalCloser {
  void operator()(GDALDataset* d) const {
    if (d) GDALClose(GDALDataset::ToHandle(d));
  }
};
using DatasetPtr = std::unique_ptr<GDALDataset, GdalCloser>;

}  // namespace

const std::vector<std::string>& standardLayerNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n{"elevation", "elevation_variance", "color_r",   "color_g",
                               "color_b",   "observations",       "roughness", "passability"};
    for (int k = 0; k < kDescriptorBins; ++k) n.push_back("descriptor_" + std::to_string(k));
    n.push_back("color_count");
    n.push_back("unobservable");
    return n;
  }();
  return names;
}

bool LoadedGrid::has(const std::string& name) const {
  for (const auto& n : names)
    if (n == name) return true;
  return false;
}

const Layer& LoadedGrid::layer(const std::string& name) const {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return layers[i];
  throw InvalidInput((dir / "grid.yaml").string() + ": no layer '" + name + "'");
}

ElevationGrid LoadedGrid::toElevationGrid(const ElevationGridOptions& options) const {
  ElevationGridLayers l;
  l.elevation = layer("elevation");
  l.elevation_variance = layer("elevation_variance");
  l.color_r = layer("color_r");
  l.color_g = layer("color_g");
  l.color_b = layer("color_b");
  l.observations = layer("observations");
  l.roughness = layer("roughness");
  l.passability = layer("passability");
  for (int k = 0; k < kDescriptorBins; ++k)
    l.descriptors[static_cast<std::size_t>(k)] = layer("descriptor_" + std::to_string(k));
  if (has("color_count")) l.color_count = layer("color_count");
  if (has("unobservable")) l.unobservable = layer("unobservable");
  return ElevationGrid::fromLayers(geometry, options, l);
}

void saveGrid(const ElevationGrid& grid, const fs::path& grid_dir,
              const Eigen::Vector3d& local_origin, const std::string& frame,
              const std::vector<std::pair<std::string, const Layer*>>& extra_layers) {
  const auto& g = grid.geometry();
  const Layer color_count = grid.colorCountLayer();
  std::vector<std::pair<std::string, const Layer*>> bands{
      {"elevation", &grid.elevation()}, {"elevation_variance", &grid.elevationVariance()},
      {"color_r", &grid.colorR()},      {"color_g", &grid.colorG()},
      {"color_b", &grid.colorB()},      {"observations", &grid.observations()},
      {"roughness", &grid.roughness()}, {"passability", &grid.passability()}};
  for (int k = 0; k < kDescriptorBins; ++k)
    bands.emplace_back("descriptor_" + std::to_string(k), &grid.descriptor(k));
  bands.emplace_back("color_count", &color_count);
  bands.emplace_back("unobservable", &grid.unobservable());
  std::set<std::string> seen;
  for (const auto& b : bands) seen.insert(b.first);
  for (const auto& [name, layer] : extra_layers) {
    if (!layer || layer->rows() != g.width || layer->cols() != g.height)
      throw InvalidInput((grid_dir / "grid.tif").string() + ": extra layer '" + name +
                         "' does not match the grid's " + std::to_string(g.width) + " x " +
                         std::to_string(g.height) + " cells");
    if (name.empty() || !seen.insert(name).second)
      throw InvalidInput((grid_dir / "grid.tif").string() + ": duplicate or empty layer name '" +
                         name + "'");
    bands.emplace_back(name, layer);
  }

  registerGdal();
  const fs::path tif = grid_dir / "grid.tif";
  writeAtomically(tif, [&](const fs::path& tmp) {
    QuietGdal quiet;
    GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GTiff");
    if (!driver) throw InvalidInput(tif.string() + ": GDAL has no GTiff driver");
    char** opts = nullptr;
    opts = CSLSetNameValue(opts, "COMPRESS", "DEFLATE");
    opts = CSLSetNameValue(opts, "PREDICTOR", "3");
    opts = CSLSetNameValue(opts, "TILED", "YES");
    opts = CSLSetNameValue(opts, "BIGTIFF", "IF_SAFER");
    opts = CSLSetNameValue(opts, "INTERLEAVE", "BAND");
    DatasetPtr ds(driver->Create(tmp.string().c_str(), g.width, g.height,
                                 static_cast<int>(bands.size()), GDT_Float32, opts));
    CSLDestroy(opts);
    if (!ds) throw InvalidInput(tif.string() + ": cannot create GeoTIFF" + QuietGdal::last());
    // Row 0 at the top (largest y): x = x0 + c·d, y = y0 + H·d − r·d.
    double gt[6] = {g.origin.x(), g.resolution, 0.0, g.origin.y() + g.height * g.resolution,
                    0.0,          -g.resolution};
    ds->SetGeoTransform(gt);
    ds->SetMetadataItem("TRAVEX_FRAME", frame.c_str());
    std::vector<float> rowbuf(static_cast<std::size_t>(g.width) * g.height);
    for (std::size_t b = 0; b < bands.size(); ++b) {
      const Layer& l = *bands[b].second;
      for (int r = 0; r < g.height; ++r) {
        const int iy = g.height - 1 - r;
        for (int ix = 0; ix < g.width; ++ix)
          rowbuf[static_cast<std::size_t>(r) * g.width + ix] = l(ix, iy);
      }
      GDALRasterBand* band = ds->GetRasterBand(static_cast<int>(b) + 1);
      band->SetDescription(bands[b].first.c_str());
      band->SetNoDataValue(std::numeric_limits<double>::quiet_NaN());
      if (band->RasterIO(GF_Write, 0, 0, g.width, g.height, rowbuf.data(), g.width, g.height,
                         GDT_Float32, 0, 0) != CE_None)
        throw InvalidInput(tif.string() + ": cannot write band '" + bands[b].first + "'" +
                           QuietGdal::last());
    }
    CPLErrorReset();
    GDALClose(GDALDataset::ToHandle(ds.release()));  // flushes; GDAL 3.6 reports through CPLError
    if (CPLGetLastErrorType() == CE_Failure || CPLGetLastErrorType() == CE_Fatal)
      throw InvalidInput(tif.string() + ": cannot finish GeoTIFF" + QuietGdal::last());
  });

  YAML::Emitter y;
  y << YAML::BeginMap;
  y << YAML::Key << "resolution" << YAML::Value << g.resolution;
  y << YAML::Key << "origin" << YAML::Value << YAML::Flow << YAML::BeginSeq << g.origin.x()
    << g.origin.y() << YAML::EndSeq;
  y << YAML::Key << "size" << YAML::Value << YAML::Flow << YAML::BeginSeq << g.width << g.height
    << YAML::EndSeq;
  y << YAML::Key << "local_origin" << YAML::Value << YAML::Flow << YAML::BeginSeq
    << local_origin.x() << local_origin.y() << local_origin.z() << YAML::EndSeq;
  y << YAML::Key << "frame" << YAML::Value << frame;
  y << YAML::Key << "file" << YAML::Value << "grid.tif";
  y << YAML::Key << "layers" << YAML::Value << YAML::BeginSeq;
  for (const auto& b : bands) y << b.first;
  y << YAML::EndSeq << YAML::EndMap;
  writeTextAtomically(grid_dir / "grid.yaml", std::string(y.c_str()) + "\n");
}

RasterInfo inspectRaster(const fs::path& file) {
  registerGdal();
  QuietGdal quiet;
  DatasetPtr ds(GDALDataset::FromHandle(GDALOpen(file.string().c_str(), GA_ReadOnly)));
  if (!ds) throw InvalidInput(file.string() + ": GDAL cannot open it" + QuietGdal::last());
  RasterInfo info;
  info.width = ds->GetRasterXSize();
  info.height = ds->GetRasterYSize();
  info.bands = ds->GetRasterCount();
  info.has_geotransform = ds->GetGeoTransform(info.geotransform.data()) == CE_None;
  if (ds->GetDriver()) info.driver = ds->GetDriver()->GetDescription();
  for (int b = 1; b <= info.bands; ++b) {
    GDALRasterBand* band = ds->GetRasterBand(b);
    info.band_types.emplace_back(GDALGetDataTypeName(band->GetRasterDataType()));
    info.band_names.emplace_back(band->GetDescription());
  }
  return info;
}

float readRasterPixel(const fs::path& file, int band, int col, int row) {
  registerGdal();
  QuietGdal quiet;
  DatasetPtr ds(GDALDataset::FromHandle(GDALOpen(file.string().c_str(), GA_ReadOnly)));
  if (!ds) throw InvalidInput(file.string() + ": GDAL cannot open it" + QuietGdal::last());
  if (band < 1 || band > ds->GetRasterCount() || col < 0 || row < 0 ||
      col >= ds->GetRasterXSize() || row >= ds->GetRasterYSize())
    throw InvalidInput(file.string() + ": no pixel (" + std::to_string(col) + ", " +
                       std::to_string(row) + ") in band " + std::to_string(band));
  float v = 0.0f;
  if (ds->GetRasterBand(band)->RasterIO(GF_Read, col, row, 1, 1, &v, 1, 1, GDT_Float32, 0, 0) !=
      CE_None)
    throw InvalidInput(file.string() + ": cannot read band " + std::to_string(band) +
                       QuietGdal::last());
  return v;
}

LoadedGrid loadGrid(const fs::path& grid_dir) {
  const fs::path yaml_path = grid_dir / "grid.yaml";
  const std::string yname = yaml_path.string();
  std::error_code ec;
  if (!fs::is_directory(grid_dir, ec))
    throw InvalidInput(grid_dir.string() + ": no such grid folder");
  if (fs::is_directory(yaml_path, ec))
    throw InvalidInput(yname + ": is a folder, not the grid's YAML file");
  if (!fs::is_regular_file(yaml_path, ec)) throw InvalidInput(yname + ": missing");
  LoadedGrid out;
  out.dir = grid_dir;
  std::string file = "grid.tif";
  try {
    const YAML::Node y = YAML::LoadFile(yname);
    if (!y.IsMap()) throw InvalidInput(yname + ": not a YAML map");
    if (const auto k = firstRepeatedKey(y))
      throw InvalidInput(yname + ": " + repeatedKeyMessage(*k));
    for (const char* key : {"resolution", "origin", "size", "layers"})
      if (!y[key]) throw InvalidInput(yname + ": missing key '" + key + "'");
    out.geometry.resolution = y["resolution"].as<double>();
    const auto origin = y["origin"].as<std::vector<double>>();
    const auto size = y["size"].as<std::vector<int>>();
    if (origin.size() != 2 || size.size() != 2)
      throw InvalidInput(yname + ": origin and size must have two entries");
    out.geometry.origin = Position2(origin[0], origin[1]);
    out.geometry.width = size[0];
    out.geometry.height = size[1];
    if (!(out.geometry.resolution > 0.0) || out.geometry.width <= 0 || out.geometry.height <= 0)
      throw InvalidInput(yname + ": resolution and size must be positive");
    if (y["local_origin"]) {
      const auto lo = y["local_origin"].as<std::vector<double>>();
      if (lo.size() != 3 && lo.size() != 2)
        throw InvalidInput(yname + ": local_origin must have three entries");
      out.local_origin = Eigen::Vector3d(lo[0], lo[1], lo.size() == 3 ? lo[2] : 0.0);
    }
    if (y["frame"]) out.frame = y["frame"].as<std::string>();
    if (y["file"]) file = y["file"].as<std::string>();
    out.names = y["layers"].as<std::vector<std::string>>();
  } catch (const YAML::Exception& e) {
    throw InvalidInput(yname + ": malformed: " + e.what());
  }
  if (out.names.empty()) throw InvalidInput(yname + ": no layers");

  const fs::path tif = grid_dir / file;
  if (!fs::is_regular_file(tif, ec)) throw InvalidInput(tif.string() + ": missing");
  registerGdal();
  QuietGdal quiet;
  DatasetPtr ds(GDALDataset::FromHandle(GDALOpen(tif.string().c_str(), GA_ReadOnly)));
  if (!ds) throw InvalidInput(tif.string() + ": not a readable GeoTIFF" + QuietGdal::last());
  const auto& g = out.geometry;
  if (ds->GetRasterXSize() != g.width || ds->GetRasterYSize() != g.height)
    throw InvalidInput(tif.string() + ": " + std::to_string(ds->GetRasterXSize()) + " x " +
                       std::to_string(ds->GetRasterYSize()) + " pixels, grid.yaml says " +
                       std::to_string(g.width) + " x " + std::to_string(g.height));
  if (ds->GetRasterCount() != static_cast<int>(out.names.size()))
    throw InvalidInput(tif.string() + ": " + std::to_string(ds->GetRasterCount()) +
                       " bands, grid.yaml names " + std::to_string(out.names.size()));
  double gt[6];
  if (ds->GetGeoTransform(gt) == CE_None) {
    const double tol = 1e-6 * std::max(1.0, g.resolution);
    const double expect[6] = {g.origin.x(), g.resolution,
                              0.0,          g.origin.y() + g.height * g.resolution,
                              0.0,          -g.resolution};
    for (int k = 0; k < 6; ++k)
      if (std::abs(gt[k] - expect[k]) > tol * std::max(1.0, std::abs(expect[k])))
        throw InvalidInput(tif.string() +
                           ": geotransform does not match grid.yaml's origin and "
                           "resolution");
  }
  std::vector<float> buf(static_cast<std::size_t>(g.width) * g.height);
  for (std::size_t b = 0; b < out.names.size(); ++b) {
    GDALRasterBand* band = ds->GetRasterBand(static_cast<int>(b) + 1);
    if (!band || band->RasterIO(GF_Read, 0, 0, g.width, g.height, buf.data(), g.width, g.height,
                                GDT_Float32, 0, 0) != CE_None)
      throw InvalidInput(tif.string() + ": cannot read band " + std::to_string(b + 1) + " ('" +
                         out.names[b] + "')" + QuietGdal::last());
    Layer l(g.width, g.height);
    for (int r = 0; r < g.height; ++r) {
      const int iy = g.height - 1 - r;
      for (int ix = 0; ix < g.width; ++ix)
        l(ix, iy) = buf[static_cast<std::size_t>(r) * g.width + ix];
    }
    out.layers.push_back(std::move(l));
  }
  return out;
}

}  // namespace travex::mapping
