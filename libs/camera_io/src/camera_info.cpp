#include "amr/camera_io/camera_info.hpp"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <system_error>

#include "amr/files/limits.hpp"
#include "amr/files/read_file.hpp"

namespace amr::camera_io {

namespace {

struct Model {
  std::string_view name;
  std::size_t coefficients;
};
constexpr std::array<Model, 3> kModels{
    {{"plumb_bob", 5}, {"rational_polynomial", 8}, {"equidistant", 4}}};

std::string formatDouble(double v) {
  std::array<char, 64> buf{};
  const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  std::string s(buf.data(), res.ptr);
  // A bare integer would read back as a double too, but keep it visibly floating point.
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string formatList(const double* data, std::size_t n) {
  std::string s = "[";
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) s += ", ";
    s += formatDouble(data[i]);
  }
  return s + "]";
}

class Reader {
 public:
  Reader(const YAML::Node& root, std::string_view source) : root_(root), source_(source) {}

  std::uint32_t size(const char* key) {
    const YAML::Node n = root_[key];
    if (!n) return missing(key), 0;
    try {
      const long long v = n.as<long long>();
      if (v <= 0 || v > 100000) {
        errors_.push_back(std::string(key) + ": must be a positive pixel count, got " +
                          std::to_string(v));
        return 0;
      }
      return static_cast<std::uint32_t>(v);
    } catch (const YAML::Exception&) {
      errors_.push_back(std::string(key) + ": expected an integer");
      return 0;
    }
  }

  std::string string(const char* key, bool required) {
    const YAML::Node n = root_[key];
    if (!n) {
      if (required) missing(key);
      return {};
    }
    if (!n.IsScalar()) {
      errors_.push_back(std::string(key) + ": expected a string");
      return {};
    }
    return n.Scalar();
  }

  // A {rows, cols, data} matrix; rows/cols must equal the expected ones when given (0 = any).
  std::vector<double> matrix(const char* key, std::size_t rows, std::size_t cols,
                             std::size_t* actual_cols = nullptr) {
    const YAML::Node n = root_[key];
    if (!n) return missing(key), std::vector<double>{};
    if (!n.IsMap()) {
      errors_.push_back(std::string(key) + ": expected a map with rows, cols and data");
      return {};
    }
    long long r = 0;
    long long c = 0;
    try {
      if (!n["rows"] || !n["cols"] || !n["data"]) {
        errors_.push_back(std::string(key) + ": needs rows, cols and data");
        return {};
      }
      r = n["rows"].as<long long>();
      c = n["cols"].as<long long>();
    } catch (const YAML::Exception&) {
      errors_.push_back(std::string(key) + ": rows and cols must be integers");
      return {};
    }
    if ((rows != 0 && r != static_cast<long long>(rows)) ||
        (cols != 0 && c != static_cast<long long>(cols)) || r < 0 || c < 0) {
      errors_.push_back(std::string(key) + ": expected " + std::to_string(rows) + "x" +
                        (cols == 0 ? std::string("n") : std::to_string(cols)) + ", got " +
                        std::to_string(r) + "x" + std::to_string(c));
      return {};
    }
    const YAML::Node data = n["data"];
    if (!data.IsSequence()) {
      errors_.push_back(std::string(key) + ".data: expected a list of numbers");
      return {};
    }
    if (data.size() != static_cast<std::size_t>(r * c)) {
      errors_.push_back(std::string(key) + ".data: has " + std::to_string(data.size()) +
                        " numbers, rows x cols = " + std::to_string(r * c));
      return {};
    }
    std::vector<double> out;
    out.reserve(data.size());
    for (std::size_t i = 0; i < data.size(); ++i) {
      double v = 0.0;
      try {
        v = data[i].as<double>();
      } catch (const YAML::Exception&) {
        errors_.push_back(std::string(key) + ".data[" + std::to_string(i) + "]: not a number");
        return {};
      }
      if (!std::isfinite(v)) {
        errors_.push_back(std::string(key) + ".data[" + std::to_string(i) + "]: not finite");
        return {};
      }
      out.push_back(v);
    }
    if (actual_cols) *actual_cols = static_cast<std::size_t>(c);
    return out;
  }

  std::vector<std::string>& errors() { return errors_; }

 private:
  void missing(const char* key) { errors_.push_back(std::string(key) + ": missing"); }

  const YAML::Node& root_;
  std::string_view source_;
  std::vector<std::string> errors_;
};

template <std::size_t N>
void copyInto(std::array<double, N>& out, const std::vector<double>& in) {
  if (in.size() == N) std::copy(in.begin(), in.end(), out.begin());
}

[[noreturn]] void fail(std::string_view source, const std::vector<std::string>& errors) {
  std::string msg = "camera_info '" + std::string(source) + "':";
  for (const auto& e : errors)
    msg += (errors.size() == 1 ? " " : "\n  ") + e;
  throw CameraInfoError(msg);
}

}  // namespace

std::vector<std::string> validateCalibration(const CameraCalibration& c) {
  std::vector<std::string> errors;
  if (c.width == 0 || c.height == 0) errors.emplace_back("image_width/image_height must be > 0");
  const auto& k = c.k;
  if (!(k[0] > 0.0) || !(k[4] > 0.0)) {
    errors.push_back("camera_matrix: focal lengths fx, fy must be positive, got " +
                     formatDouble(k[0]) + ", " + formatDouble(k[4]));
  }
  if (k[3] != 0.0 || k[6] != 0.0 || k[7] != 0.0 || k[8] != 1.0) {
    errors.emplace_back("camera_matrix: must be [fx s cx; 0 fy cy; 0 0 1]");
  }
  if (!(c.p[0] > 0.0) || !(c.p[5] > 0.0)) {
    errors.push_back("projection_matrix: focal lengths P[0], P[5] must be positive, got " +
                     formatDouble(c.p[0]) + ", " + formatDouble(c.p[5]));
  }
  if (c.p[8] != 0.0 || c.p[9] != 0.0 || c.p[10] != 1.0) {
    errors.emplace_back("projection_matrix: third row must be [0 0 1 Tz]");
  }
  for (double v : c.k)
    if (!std::isfinite(v)) errors.emplace_back("camera_matrix: not finite");
  const Model* model = nullptr;
  for (const auto& m : kModels)
    if (m.name == c.distortion_model) model = &m;
  if (!model) {
    errors.push_back("distortion_model: '" + c.distortion_model +
                     "' is not one of plumb_bob, rational_polynomial, equidistant");
  } else if (c.d.size() != model->coefficients) {
    errors.push_back("distortion_coefficients: " + c.distortion_model + " needs " +
                     std::to_string(model->coefficients) + ", got " + std::to_string(c.d.size()));
  }
  return errors;
}

CameraCalibration parseCameraInfo(std::string_view yaml, std::string_view source) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml));
  } catch (const YAML::Exception& e) {
    fail(source, {std::string("not valid YAML: ") + e.what()});
  }
  if (!root.IsMap()) fail(source, {"expected a YAML map at the top level"});
  Reader rd(root, source);
  CameraCalibration c;
  c.width = rd.size("image_width");
  c.height = rd.size("image_height");
  c.camera_name = rd.string("camera_name", false);
  copyInto(c.k, rd.matrix("camera_matrix", 3, 3));
  c.distortion_model = rd.string("distortion_model", true);
  c.d = rd.matrix("distortion_coefficients", 1, 0);
  copyInto(c.r, rd.matrix("rectification_matrix", 3, 3));
  copyInto(c.p, rd.matrix("projection_matrix", 3, 4));
  if (!rd.errors().empty()) fail(source, rd.errors());
  const auto errors = validateCalibration(c);
  if (!errors.empty()) fail(source, errors);
  return c;
}

CameraCalibration loadCameraInfo(const std::filesystem::path& path) {
  auto text = files::readTextFile(path, files::kMaxCameraInfoFileBytes);
  if (!text) throw CameraInfoError(text.error().message("camera_info"));
  return parseCameraInfo(text.value(), path.string());
}

std::string toCameraInfoYaml(const CameraCalibration& c) {
  std::string y;
  y += "image_width: " + std::to_string(c.width) + "\n";
  y += "image_height: " + std::to_string(c.height) + "\n";
  y += "camera_name: " + (c.camera_name.empty() ? std::string("\"\"") : c.camera_name) + "\n";
  y += "camera_matrix:\n  rows: 3\n  cols: 3\n  data: " + formatList(c.k.data(), 9) + "\n";
  y += "distortion_model: " + c.distortion_model + "\n";
  y += "distortion_coefficients:\n  rows: 1\n  cols: " + std::to_string(c.d.size()) +
       "\n  data: " + formatList(c.d.data(), c.d.size()) + "\n";
  y += "rectification_matrix:\n  rows: 3\n  cols: 3\n  data: " + formatList(c.r.data(), 9) + "\n";
  y += "projection_matrix:\n  rows: 3\n  cols: 4\n  data: " + formatList(c.p.data(), 12) + "\n";
  return y;
}

void writeCameraInfo(const std::filesystem::path& path, const CameraCalibration& calibration) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << toCameraInfoYaml(calibration);
  out.flush();
  if (!out) throw CameraInfoError("camera_info '" + path.string() + "': cannot write the file");
}

CameraCalibration scaleCalibration(const CameraCalibration& c, std::uint32_t width,
                                   std::uint32_t height) {
  if (width == 0 || height == 0 || c.width == 0 || c.height == 0) {
    throw CameraInfoError("scaleCalibration: image sizes must be positive");
  }
  const double sx = static_cast<double>(width) / c.width;
  const double sy = static_cast<double>(height) / c.height;
  CameraCalibration out = c;
  out.width = width;
  out.height = height;
  out.k[0] = c.k[0] * sx;                // fx
  out.k[1] = c.k[1] * sx;                // skew: u per unit y
  out.k[2] = (c.k[2] + 0.5) * sx - 0.5;  // cx
  out.k[4] = c.k[4] * sy;                // fy
  out.k[5] = (c.k[5] + 0.5) * sy - 0.5;  // cy
  out.p[0] = c.p[0] * sx;
  out.p[1] = c.p[1] * sx;
  out.p[2] = (c.p[2] + 0.5) * sx - 0.5;
  out.p[3] = c.p[3] * sx;  // Tx = -fx' * baseline
  out.p[5] = c.p[5] * sy;
  out.p[6] = (c.p[6] + 0.5) * sy - 0.5;
  out.p[7] = c.p[7] * sy;  // Ty
  // u' = sx u + (sx - 1) / 2 applied to the homogeneous row [0 0 1 Tz] as well.
  if (c.p[11] != 0.0) {
    out.p[3] += (sx - 1.0) * 0.5 * c.p[11];
    out.p[7] += (sy - 1.0) * 0.5 * c.p[11];
  }
  return out;
}

}  // namespace amr::camera_io
