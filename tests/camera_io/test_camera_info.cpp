// camera_info YAML: golden files in both directions, every bad-file error names its key, and
// scaling the intrinsics to another resolution.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "amr/camera_io/camera_info.hpp"
#include "amr/files/limits.hpp"
#include "fixture.hpp"

namespace {

using amr::camera_io::CameraCalibration;
using amr::camera_io::CameraInfoError;
using amr::camera_io::loadCameraInfo;
using amr::camera_io::parseCameraInfo;
using amr::camera_io::scaleCalibration;
using amr::camera_io::toCameraInfoYaml;

std::string dataFile(const std::string& name) {
  return std::string(AMR_SOURCE_DIR) + "/tests/camera_io/data/" + name;
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The calibration that golden_written.yaml holds.
CameraCalibration goldenCalibration() {
  CameraCalibration c;
  c.width = 848;
  c.height = 480;
  c.camera_name = "d435i_depth";
  c.k = {421.618, 0.0, 424.5, 0.0, 421.618, 238.25, 0.0, 0.0, 1.0};
  c.distortion_model = "plumb_bob";
  c.d = {0.1, -0.25, 0.001, -0.002, 1e-05};
  c.r = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  c.p = {421.618, 0.0, 424.5, -21.0809, 0.0, 421.618, 238.25, 0.0, 0.0, 0.0, 1.0, 0.0};
  return c;
}

std::string errorOf(const std::string& yaml) {
  try {
    (void)parseCameraInfo(yaml, "test.yaml");
  } catch (const CameraInfoError& e) {
    return e.what();
  }
  return "";
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  return text;
}

TEST(CameraInfo, WritesTheGoldenFile) {
  EXPECT_EQ(toCameraInfoYaml(goldenCalibration()), readFile(dataFile("golden_written.yaml")));
}

TEST(CameraInfo, ReadsTheGoldenFile) {
  EXPECT_EQ(loadCameraInfo(dataFile("golden_written.yaml")), goldenCalibration());
}

TEST(CameraInfo, ReadsTheRosCalibrationParserLayout) {
  const CameraCalibration c = loadCameraInfo(dataFile("ros_style.yaml"));
  EXPECT_EQ(c.width, 640u);
  EXPECT_EQ(c.height, 480u);
  EXPECT_EQ(c.camera_name, "narrow_stereo");
  EXPECT_EQ(c.k, (std::array<double, 9>{384.12345, 0, 319.5, 0, 384.5, 239.75, 0, 0, 1}));
  EXPECT_EQ(c.distortion_model, "rational_polynomial");
  EXPECT_EQ(c.d, (std::vector<double>{-0.1, 0.02, 0.0, 0.0, 0.0, 0.3, -0.04, 0.005}));
  EXPECT_EQ(c.r, (std::array<double, 9>{1, 0, 0, 0, 1, 0, 0, 0, 1}));
  EXPECT_EQ(c.p, (std::array<double, 12>{380, 0, 320, 0, 0, 381, 240, 0, 0, 0, 1, 0}));
}

TEST(CameraInfo, WriteThenLoadGivesTheSameCalibration) {
  amr::camera_io::test::TempDir dir("caminfo_roundtrip");
  CameraCalibration c = loadCameraInfo(dataFile("ros_style.yaml"));
  c.k[0] = 1.0 / 3.0 * 1000.0;  // needs all 17 digits
  c.p[0] = c.k[0];
  amr::camera_io::writeCameraInfo(dir / "c.yaml", c);
  EXPECT_EQ(loadCameraInfo(dir / "c.yaml"), c);
}

TEST(CameraInfo, ShippedCalibrationsLoad) {
  for (const char* name : {"camera_front_depth.yaml", "camera_rear_depth.yaml"}) {
    const CameraCalibration c =
        loadCameraInfo(std::string(AMR_SOURCE_DIR) + "/config/camera/" + name);
    EXPECT_EQ(c.width, 848u) << name;
    EXPECT_EQ(c.height, 480u) << name;
    EXPECT_GT(c.k[0], 0.0) << name;
  }
}

struct BadCase {
  const char* what;
  const char* from;
  const char* to;
  const char* expected;  // part of the error message
};

TEST(CameraInfo, EachBadFileErrorNamesTheKey) {
  const std::string golden = readFile(dataFile("golden_written.yaml"));
  const std::vector<BadCase> cases = {
      {"missing width", "image_width: 848\n", "", "image_width: missing"},
      {"missing height", "image_height: 480\n", "", "image_height: missing"},
      {"zero width", "image_width: 848", "image_width: 0", "image_width: must be a positive"},
      {"text height", "image_height: 480", "image_height: tall",
       "image_height: expected an integer"},
      {"missing camera_matrix",
       "camera_matrix:\n  rows: 3\n  cols: 3\n  data: [421.618, 0.0, 424.5, 0.0, 421.618, 238.25, "
       "0.0, 0.0, 1.0]\n",
       "", "camera_matrix: missing"},
      {"camera_matrix 2x3", "camera_matrix:\n  rows: 3", "camera_matrix:\n  rows: 2",
       "camera_matrix: expected 3x3, got 2x3"},
      {"camera_matrix short data",
       "data: [421.618, 0.0, 424.5, 0.0, 421.618, 238.25, 0.0, 0.0, 1.0]",
       "data: [421.618, 0.0, 424.5]", "camera_matrix.data: has 3 numbers"},
      {"camera_matrix not a number",
       "data: [421.618, 0.0, 424.5, 0.0, 421.618, 238.25, 0.0, 0.0, 1.0]",
       "data: [421.618, 0.0, abc, 0.0, 421.618, 238.25, 0.0, 0.0, 1.0]",
       "camera_matrix.data[2]: not a number"},
      {"camera_matrix not finite",
       "data: [421.618, 0.0, 424.5, 0.0, 421.618, 238.25, 0.0, 0.0, 1.0]",
       "data: [421.618, 0.0, .nan, 0.0, 421.618, 238.25, 0.0, 0.0, 1.0]",
       "camera_matrix.data[2]: not finite"},
      {"camera_matrix scalar",
       "camera_matrix:\n  rows: 3\n  cols: 3\n  data: [421.618, 0.0, 424.5, 0.0, 421.618, 238.25, "
       "0.0, 0.0, 1.0]",
       "camera_matrix: 5", "camera_matrix: expected a map"},
      {"camera_matrix without data",
       "camera_matrix:\n  rows: 3\n  cols: 3\n  data: [421.618, 0.0, 424.5, 0.0, 421.618, 238.25, "
       "0.0, 0.0, 1.0]",
       "camera_matrix:\n  rows: 3\n  cols: 3", "camera_matrix: needs rows, cols and data"},
      {"negative focal length", "data: [421.618, 0.0, 424.5, 0.0, 421.618, 238.25, 0.0, 0.0, 1.0]",
       "data: [-421.618, 0.0, 424.5, 0.0, 421.618, 238.25, 0.0, 0.0, 1.0]",
       "camera_matrix: focal lengths"},
      {"camera_matrix last row", "238.25, 0.0, 0.0, 1.0]", "238.25, 0.0, 0.0, 2.0]",
       "camera_matrix: must be [fx s cx; 0 fy cy; 0 0 1]"},
      {"missing distortion_model", "distortion_model: plumb_bob\n", "",
       "distortion_model: missing"},
      {"unknown distortion_model", "distortion_model: plumb_bob", "distortion_model: fisheye9",
       "distortion_model: 'fisheye9' is not one of"},
      {"distortion count", "  cols: 5\n  data: [0.1, -0.25, 0.001, -0.002, 1e-05]",
       "  cols: 4\n  data: [0.1, -0.25, 0.001, -0.002]",
       "distortion_coefficients: plumb_bob needs 5, got 4"},
      {"distortion rows", "distortion_coefficients:\n  rows: 1",
       "distortion_coefficients:\n  rows: 2", "distortion_coefficients: expected 1x"},
      {"missing rectification",
       "rectification_matrix:", "rectification_matrix_typo:", "rectification_matrix: missing"},
      {"projection 3x3", "projection_matrix:\n  rows: 3\n  cols: 4",
       "projection_matrix:\n  rows: 3\n  cols: 3", "projection_matrix: expected 3x4, got 3x3"},
      {"projection third row", "-21.0809, 0.0, 421.618, 238.25, 0.0, 0.0, 0.0, 1.0, 0.0]",
       "-21.0809, 0.0, 421.618, 238.25, 0.0, 0.0, 1.0, 1.0, 0.0]",
       "projection_matrix: third row must be [0 0 1 Tz]"},
      {"missing projection", "projection_matrix:", "projection:", "projection_matrix: missing"},
  };
  for (const auto& c : cases) {
    const std::string err = errorOf(replaced(golden, c.from, c.to));
    EXPECT_NE(err.find(c.expected), std::string::npos)
        << c.what << ": expected '" << c.expected << "' in '" << err << "'";
    EXPECT_NE(err.find("test.yaml"), std::string::npos) << c.what << ": " << err;
  }
}

TEST(CameraInfo, NotYamlOrNotAMapOrMissingFileIsAnError) {
  EXPECT_NE(errorOf("image_width: [1, 2\n").find("not valid YAML"), std::string::npos);
  EXPECT_NE(errorOf("- 1\n- 2\n").find("expected a YAML map"), std::string::npos);
  EXPECT_NE(errorOf("").find("expected a YAML map"), std::string::npos);
  try {
    (void)loadCameraInfo("/nonexistent/amr_camera.yaml");
    ADD_FAILURE() << "no error";
  } catch (const CameraInfoError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/amr_camera.yaml"), std::string::npos);
  }
}

std::string loadError(const std::filesystem::path& path) {
  try {
    (void)loadCameraInfo(path);
  } catch (const CameraInfoError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error for " << path;
  return {};
}

TEST(CameraInfo, NotARegularFileIsAnError) {
  EXPECT_EQ(loadError("/dev/zero"),
            "camera_info '/dev/zero' is a character device, not a regular file");
  amr::camera_io::test::TempDir dir("info_special");
  EXPECT_EQ(loadError(dir.path()),
            "camera_info '" + dir.path().string() + "' is a directory, not a regular file");
  ASSERT_EQ(::mkfifo((dir / "fifo.yaml").c_str(), 0600), 0);
  EXPECT_EQ(loadError(dir / "fifo.yaml"),  // and does not block
            "camera_info '" + (dir / "fifo.yaml").string() + "' is a FIFO, not a regular file");
}

TEST(CameraInfo, FileOverTheSizeLimitIsAnError) {
  amr::camera_io::test::TempDir dir("info_big");
  std::string text = readFile(dataFile("ros_style.yaml")) + "#";
  text += std::string(amr::files::kMaxCameraInfoFileBytes + 1 - text.size(), ' ');
  amr::camera_io::test::writeText(dir / "big.yaml", text);
  EXPECT_EQ(loadError(dir / "big.yaml"), "camera_info '" + (dir / "big.yaml").string() +
                                             "' is 1048577 bytes, more than the limit of 1 MiB");
}

TEST(CameraInfo, SeveralProblemsAreAllListed) {
  const std::string err = errorOf("image_width: 0\ncamera_name: x\n");
  for (const char* key : {"image_width", "image_height", "camera_matrix", "distortion_model",
                          "distortion_coefficients", "rectification_matrix", "projection_matrix"}) {
    EXPECT_NE(err.find(key), std::string::npos) << key << " in " << err;
  }
}

TEST(CameraInfo, ScalingKeepsPixelCentresOnTheSameRays) {
  const CameraCalibration full = goldenCalibration();
  const CameraCalibration small = scaleCalibration(full, 160, 120);
  const double sx = 160.0 / 848.0;
  const double sy = 120.0 / 480.0;
  EXPECT_EQ(small.width, 160u);
  EXPECT_EQ(small.height, 120u);
  EXPECT_DOUBLE_EQ(small.k[0], 421.618 * sx);
  EXPECT_DOUBLE_EQ(small.k[4], 421.618 * sy);
  EXPECT_DOUBLE_EQ(small.k[2], (424.5 + 0.5) * sx - 0.5);
  EXPECT_DOUBLE_EQ(small.k[5], (238.25 + 0.5) * sy - 0.5);
  EXPECT_DOUBLE_EQ(small.p[3], -21.0809 * sx);  // Tx scales with fx
  EXPECT_EQ(small.d, full.d);
  EXPECT_EQ(small.r, full.r);
  // A point seen at full-resolution pixel (u, v) lies at ((u + .5) s - .5, ...) in the small one.
  const double x = 0.31;
  const double y = -0.12;
  const double z = 2.5;
  const double u = full.k[0] * x / z + full.k[2];
  const double v = full.k[4] * y / z + full.k[5];
  EXPECT_NEAR(small.k[0] * x / z + small.k[2], (u + 0.5) * sx - 0.5, 1e-9);
  EXPECT_NEAR(small.k[4] * y / z + small.k[5], (v + 0.5) * sy - 0.5, 1e-9);
  // The left edge of pixel 0 (u = -0.5) stays the left edge.
  EXPECT_NEAR(small.k[2] - (full.k[2] + 0.5) * sx, -0.5, 1e-12);
  EXPECT_THROW((void)scaleCalibration(full, 0, 120), CameraInfoError);
}

}  // namespace
