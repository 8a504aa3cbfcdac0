#include "amr/maps/map_io.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <system_error>

#include "amr/files/limits.hpp"
#include "amr/files/read_file.hpp"

namespace amr::maps {

namespace {

namespace fs = std::filesystem;

std::string quoted(const fs::path& p) {
  return "'" + p.string() + "'";
}

class YamlReader {
 public:
  YamlReader(const YAML::Node& root, const fs::path& path) : root_(root), path_(path) {}

  [[noreturn]] void fail(MapErrorKind kind, const std::string& key, const std::string& why) const {
    throw MapError(kind, "map YAML " + quoted(path_) + ": key '" + key + "' " + why);
  }

  YAML::Node required(const std::string& key) const {
    const YAML::Node node = root_[key];
    if (!node.IsDefined()) fail(MapErrorKind::kMissingKey, key, "is missing (required)");
    if (node.IsNull()) fail(MapErrorKind::kBadValue, key, "has no value");
    return node;
  }

  static std::string describe(const YAML::Node& node) {
    if (node.IsScalar()) return "'" + node.Scalar() + "'";
    if (node.IsSequence()) return "a sequence";
    if (node.IsMap()) return "a mapping";
    return "null";
  }

  double number(const YAML::Node& node, const std::string& key) const {
    double v = 0.0;
    if (!node.IsScalar() || !YAML::convert<double>::decode(node, v)) {
      fail(MapErrorKind::kBadValue, key, "must be a number, got " + describe(node));
    }
    if (!std::isfinite(v))
      fail(MapErrorKind::kBadValue, key, "must be finite, got " + describe(node));
    return v;
  }

  std::string text(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar())
      fail(MapErrorKind::kBadValue, key, "must be a string, got " + describe(node));
    return node.Scalar();
  }

  bool flag(const YAML::Node& node, const std::string& key) const {
    if (node.IsScalar()) {
      int i = 0;
      if (YAML::convert<int>::decode(node, i) && (i == 0 || i == 1)) return i == 1;
      bool b = false;
      if (YAML::convert<bool>::decode(node, b)) return b;
    }
    fail(MapErrorKind::kBadValue, key, "must be 0, 1, true or false, got " + describe(node));
  }

 private:
  const YAML::Node& root_;
  fs::path path_;
};

std::string formatNumber(double v) {
  if (v == 0.0) return "0";  // also folds -0
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, res.ptr);
}

bool plainFileName(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '_' || c == '-' || c == '.';
  });
}

void checkGridForSaving(const OccupancyGrid& grid) {
  std::vector<std::string> errors = grid.validate();
  if (grid.width > kMaxImageDimension || grid.height > kMaxImageDimension) {
    errors.push_back("grid larger than " + std::to_string(kMaxImageDimension) + " cells a side");
  }
  if (!errors.empty()) {
    std::string msg = "saveMap: invalid grid:";
    for (const auto& e : errors)
      msg += " " + e + ";";
    throw MapError(MapErrorKind::kBadGrid, msg);
  }
}

}  // namespace

std::string_view toString(MapMode mode) {
  switch (mode) {
    case MapMode::kTrinary:
      return "trinary";
    case MapMode::kScale:
      return "scale";
    case MapMode::kRaw:
      return "raw";
  }
  return "trinary";
}

std::optional<MapMode> parseMapMode(std::string_view text) {
  std::string lower(text);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (lower == "trinary") return MapMode::kTrinary;
  if (lower == "scale") return MapMode::kScale;
  if (lower == "raw") return MapMode::kRaw;
  return std::nullopt;
}

std::string_view toString(ImageFormat format) {
  return format == ImageFormat::kPng ? "png" : "pgm";
}

std::vector<std::string> MapMetadata::validate() const {
  std::vector<std::string> errors;
  if (!std::isfinite(resolution_m) || resolution_m <= 0.0) {
    errors.push_back("key 'resolution' must be > 0, got " + formatNumber(resolution_m));
  }
  if (!std::isfinite(origin.x) || !std::isfinite(origin.y) || !std::isfinite(origin.yaw)) {
    errors.push_back("key 'origin' must hold finite numbers");
  }
  if (!(occupied_thresh >= 0.0 && occupied_thresh <= 1.0)) {
    errors.push_back("key 'occupied_thresh' must be within [0, 1], got " +
                     formatNumber(occupied_thresh));
  }
  if (!(free_thresh >= 0.0 && free_thresh <= 1.0)) {
    errors.push_back("key 'free_thresh' must be within [0, 1], got " + formatNumber(free_thresh));
  }
  if (!(free_thresh < occupied_thresh)) {
    errors.push_back("key 'free_thresh' (" + formatNumber(free_thresh) +
                     ") must be smaller than key 'occupied_thresh' (" +
                     formatNumber(occupied_thresh) + ")");
  }
  if (image_path.empty()) errors.push_back("key 'image' is empty");
  return errors;
}

MapMetadata parseMapYaml(std::string_view yaml_text, const fs::path& yaml_path) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml_text));
  } catch (const YAML::Exception& e) {
    throw MapError(MapErrorKind::kYamlSyntax, "map YAML " + quoted(yaml_path) +
                                                  ": syntax error at line " +
                                                  std::to_string(e.mark.line + 1) + ", column " +
                                                  std::to_string(e.mark.column + 1) + ": " + e.msg);
  } catch (const std::exception& e) {
    throw MapError(MapErrorKind::kYamlSyntax,
                   "map YAML " + quoted(yaml_path) + ": cannot parse: " + e.what());
  }
  if (!root.IsMap()) {
    throw MapError(MapErrorKind::kYamlSyntax, "map YAML " + quoted(yaml_path) +
                                                  ": expected a mapping of keys (image, "
                                                  "resolution, origin, ...), got " +
                                                  (root.IsNull() ? std::string("an empty document")
                                                                 : YamlReader::describe(root)));
  }

  const YamlReader r(root, yaml_path);
  MapMetadata meta;
  meta.yaml_path = yaml_path;

  try {
    const std::string image = r.text(r.required("image"), "image");
    if (image.empty()) r.fail(MapErrorKind::kBadValue, "image", "is empty");
    const fs::path image_path(image);
    meta.image_path = image_path.is_absolute() ? image_path : yaml_path.parent_path() / image_path;

    meta.resolution_m = r.number(r.required("resolution"), "resolution");
    if (meta.resolution_m <= 0.0) {
      r.fail(MapErrorKind::kBadValue, "resolution",
             "must be > 0 (m/cell), got " + formatNumber(meta.resolution_m));
    }

    const YAML::Node origin = r.required("origin");
    if (!origin.IsSequence() || origin.size() != 3) {
      r.fail(MapErrorKind::kBadValue, "origin",
             "must be a sequence of 3 numbers [x, y, yaw], got " +
                 (origin.IsSequence() ? std::to_string(origin.size()) + " elements"
                                      : YamlReader::describe(origin)));
    }
    meta.origin.x = r.number(origin[0], "origin");
    meta.origin.y = r.number(origin[1], "origin");
    meta.origin.yaw = r.number(origin[2], "origin");

    meta.negate = r.flag(r.required("negate"), "negate");
    meta.occupied_thresh = r.number(r.required("occupied_thresh"), "occupied_thresh");
    meta.free_thresh = r.number(r.required("free_thresh"), "free_thresh");

    const YAML::Node mode = root["mode"];
    if (mode.IsDefined() && !mode.IsNull()) {
      const std::string m = r.text(mode, "mode");
      const auto parsed = parseMapMode(m);
      if (!parsed)
        r.fail(MapErrorKind::kBadValue, "mode", "must be trinary, scale or raw, got '" + m + "'");
      meta.mode = *parsed;
    }
  } catch (const MapError&) {
    throw;
  } catch (const std::exception& e) {
    // yaml-cpp can still throw on odd documents (e.g. a sequence indexed as a map).
    throw MapError(MapErrorKind::kBadValue, "map YAML " + quoted(yaml_path) + ": " + e.what());
  }

  const std::vector<std::string> errors = meta.validate();
  if (!errors.empty()) {
    std::string msg = "map YAML " + quoted(yaml_path) + ": " + errors.front();
    for (std::size_t i = 1; i < errors.size(); ++i)
      msg += "; " + errors[i];
    throw MapError(MapErrorKind::kBadValue, msg);
  }
  return meta;
}

MapMetadata loadMapYaml(const fs::path& yaml_path) {
  auto text = files::readTextFile(yaml_path, files::kMaxMapYamlBytes);
  if (!text) throw MapError(MapErrorKind::kIo, text.error().message("map YAML"));
  return parseMapYaml(text.value(), yaml_path);
}

OccupancyGrid imageToGrid(const Image& image, const MapMetadata& meta) {
  const std::uint64_t count = static_cast<std::uint64_t>(image.width) * image.height;
  if (image.width == 0 || image.height == 0 || image.width > kMaxImageDimension ||
      image.height > kMaxImageDimension || image.channels < 1 || image.channels > 4 ||
      image.maxval == 0 || image.samples.size() != count * image.channels) {
    throw MapError(MapErrorKind::kBadImage,
                   "image " + quoted(meta.image_path) + ": inconsistent decoded image");
  }
  OccupancyGrid grid;
  grid.resolution_m = meta.resolution_m;
  grid.origin = meta.origin;
  grid.width = image.width;
  grid.height = image.height;
  grid.data.assign(count, OccupancyGrid::kUnknown);

  const bool alpha = image.hasAlpha();
  const std::uint32_t colour_channels = alpha ? image.channels - 1 : image.channels;
  const std::uint64_t maxval = image.maxval;
  // Nav2 averages red, green and blue (grey counts as three equal channels) and, in trinary
  // mode only, the alpha value as a fourth channel. Working with the integer sum and a single
  // division keeps results exact at decimal thresholds that equal k/255.
  const bool average_alpha = alpha && meta.mode == MapMode::kTrinary;
  const std::uint64_t den = maxval * (average_alpha ? 4 : 3);

  for (std::uint32_t row = 0; row < image.height; ++row) {
    const std::uint32_t y = image.height - 1 - row;  // row 0 of the image is the top
    for (std::uint32_t x = 0; x < image.width; ++x) {
      std::uint64_t sum = 0;
      if (colour_channels == 1) {
        sum = 3ULL * image.sample(x, row, 0);
      } else {
        for (std::uint32_t c = 0; c < 3; ++c)
          sum += image.sample(x, row, c);
      }
      const std::uint64_t a = alpha ? image.sample(x, row, image.channels - 1) : maxval;
      if (average_alpha) sum += a;
      if (sum > den || a > maxval) {
        throw MapError(MapErrorKind::kBadImage,
                       "image " + quoted(meta.image_path) + ": sample above maxval at row " +
                           std::to_string(row) + ", column " + std::to_string(x));
      }

      const double shade = static_cast<double>(sum) / static_cast<double>(den);
      const double occ =
          meta.negate ? shade : static_cast<double>(den - sum) / static_cast<double>(den);

      std::int8_t cell = OccupancyGrid::kUnknown;
      switch (meta.mode) {
        case MapMode::kTrinary:
          if (meta.occupied_thresh < occ) {
            cell = OccupancyGrid::kOccupied;
          } else if (occ < meta.free_thresh) {
            cell = OccupancyGrid::kFree;
          }
          break;
        case MapMode::kScale:
          if (a != maxval) {
            cell = OccupancyGrid::kUnknown;
          } else if (meta.occupied_thresh < occ) {
            cell = OccupancyGrid::kOccupied;
          } else if (occ < meta.free_thresh) {
            cell = OccupancyGrid::kFree;
          } else {
            const double v = std::rint((occ - meta.free_thresh) /
                                       (meta.occupied_thresh - meta.free_thresh) * 100.0);
            cell = static_cast<std::int8_t>(std::clamp(v, 0.0, 100.0));
          }
          break;
        case MapMode::kRaw: {
          // Nav2 ignores `negate` here and rescales to 8 bits.
          const double v = std::round(255.0 * static_cast<double>(sum) / static_cast<double>(den));
          if (v >= 0.0 && v <= 100.0) cell = static_cast<std::int8_t>(v);
          break;
        }
      }
      grid.data[grid.index(x, y)] = cell;
    }
  }
  return grid;
}

OccupancyGrid loadMap(const fs::path& yaml_path) {
  const MapMetadata meta = loadMapYaml(yaml_path);
  try {
    return imageToGrid(readImage(meta.image_path), meta);
  } catch (const MapError& e) {
    throw MapError(e.kind(), "map YAML " + quoted(yaml_path) + ": key 'image': " + e.what());
  }
}

std::vector<std::string> SaveParams::validate() const {
  std::vector<std::string> errors;
  if (!(occupied_thresh >= 0.0 && occupied_thresh <= 1.0)) {
    errors.push_back("occupied_thresh must be within [0, 1], got " + formatNumber(occupied_thresh));
  }
  if (!(free_thresh >= 0.0 && free_thresh <= 1.0)) {
    errors.push_back("free_thresh must be within [0, 1], got " + formatNumber(free_thresh));
  }
  if (!(free_thresh < occupied_thresh)) {
    errors.push_back("free_thresh must be smaller than occupied_thresh");
  }
  if (mode == MapMode::kScale && image_format == ImageFormat::kPgm) {
    errors.push_back("mode 'scale' needs transparency for unknown cells; use image_format png");
  }
  return errors;
}

Image gridToImage(const OccupancyGrid& grid, const SaveParams& params) {
  checkGridForSaving(grid);
  Image img;
  img.width = grid.width;
  img.height = grid.height;
  img.maxval = 255;
  img.channels = params.mode == MapMode::kScale ? 2 : 1;
  img.samples.resize(static_cast<std::size_t>(img.width) * img.height * img.channels);

  const auto free_int = static_cast<int>(std::rint(params.free_thresh * 100.0));
  const auto occupied_int = static_cast<int>(std::rint(params.occupied_thresh * 100.0));
  std::size_t k = 0;
  for (std::uint32_t row = 0; row < img.height; ++row) {
    const std::uint32_t y = img.height - 1 - row;
    for (std::uint32_t x = 0; x < img.width; ++x) {
      // Occupancy is signed by definition (-1 = unknown), so the sign extension is wanted.
      const int v = grid.data[grid.index(x, y)];  // NOLINT(bugprone-signed-char-misuse)
      const bool known = v >= 0 && v <= 100;
      switch (params.mode) {
        case MapMode::kTrinary:
          img.samples[k++] = !known ? 205 : v <= free_int ? 254 : v >= occupied_int ? 0 : 205;
          break;
        case MapMode::kScale:
          img.samples[k++] =
              known ? static_cast<std::uint16_t>(std::lround(255.0 * (100 - v) / 100.0)) : 128;
          img.samples[k++] = known ? 255 : 0;
          break;
        case MapMode::kRaw:
          img.samples[k++] = known ? static_cast<std::uint16_t>(v) : 255;
          break;
      }
    }
  }
  return img;
}

std::string mapYamlText(const OccupancyGrid& grid, const SaveParams& params,
                        const std::string& image_file_name) {
  YAML::Emitter e;
  e << YAML::BeginMap;
  e << YAML::Key << "image" << YAML::Value;
  if (plainFileName(image_file_name)) {
    e << image_file_name;
  } else {
    e << YAML::DoubleQuoted << image_file_name;
  }
  e << YAML::Key << "mode" << YAML::Value << std::string(toString(params.mode));
  e << YAML::Key << "resolution" << YAML::Value << formatNumber(grid.resolution_m);
  e << YAML::Key << "origin" << YAML::Value << YAML::Flow << YAML::BeginSeq
    << formatNumber(grid.origin.x) << formatNumber(grid.origin.y) << formatNumber(grid.origin.yaw)
    << YAML::EndSeq;
  e << YAML::Key << "negate" << YAML::Value << 0;
  e << YAML::Key << "occupied_thresh" << YAML::Value << formatNumber(params.occupied_thresh);
  e << YAML::Key << "free_thresh" << YAML::Value << formatNumber(params.free_thresh);
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

SavedMapFiles saveMap(const OccupancyGrid& grid, const fs::path& basename,
                      const SaveParams& params) {
  const std::vector<std::string> errors = params.validate();
  if (!errors.empty()) {
    std::string msg = "saveMap " + quoted(basename) + ": invalid SaveParams:";
    for (const auto& err : errors)
      msg += " " + err + ";";
    throw MapError(MapErrorKind::kBadGrid, msg);
  }
  if (basename.empty() || basename.filename().empty()) {
    throw MapError(MapErrorKind::kBadGrid, "saveMap: empty file base name");
  }
  const Image image = gridToImage(grid, params);

  SavedMapFiles files;
  files.image_path = basename;
  files.image_path += "." + std::string(toString(params.image_format));
  files.yaml_path = basename;
  files.yaml_path += ".yaml";
  writeImage(image, files.image_path, params.image_format);

  const std::string yaml = mapYamlText(grid, params, files.image_path.filename().string());
  fs::path tmp = files.yaml_path;
  tmp += ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw MapError(MapErrorKind::kIo, "saveMap: cannot create " + quoted(tmp));
    out << yaml;
    out.close();
    if (!out) throw MapError(MapErrorKind::kIo, "saveMap: cannot write " + quoted(tmp));
  }
  std::error_code ec;
  fs::rename(tmp, files.yaml_path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw MapError(MapErrorKind::kIo, "saveMap: cannot rename to " + quoted(files.yaml_path));
  }
  return files;
}

}  // namespace amr::maps
