#include <gtest/gtest.h>
#include <sys/stat.h>

#include <random>
#include <string>

#include "amr/files/limits.hpp"
#include "amr/maps/map_io.hpp"
#include "test_util.hpp"

namespace amr::maps {
namespace {

using testing::dataDir;
using testing::pgmRow;

class MapErrors : public testing::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    write("ok.pgm", pgmRow({0, 128, 255}));
  }

  // Writes `yaml_text` as a map YAML and expects loadMap to throw `kind` with every needle.
  void expectError(const std::string& yaml_text, MapErrorKind kind,
                   const std::vector<std::string>& needles, const std::string& file = "bad.yaml") {
    const auto path = write(file, yaml_text);
    expectErrorAt(path, kind, needles);
  }
  static void expectErrorAt(const std::filesystem::path& path, MapErrorKind kind,
                            std::vector<std::string> needles) {
    needles.push_back(path.filename().string());  // every message names the file
    try {
      loadMap(path);
      FAIL() << "loaded " << path << ", expected " << toString(kind);
    } catch (const MapError& e) {
      EXPECT_EQ(e.kind(), kind) << e.what();
      for (const auto& n : needles) {
        EXPECT_NE(std::string(e.what()).find(n), std::string::npos)
            << "'" << n << "' not in: " << e.what();
      }
    }
  }
};

const std::string kRes = "resolution: 0.05\n";
const std::string kOrigin = "origin: [0.0, 0.0, 0.0]\n";
const std::string kNeg = "negate: 0\n";
const std::string kThr = "occupied_thresh: 0.65\nfree_thresh: 0.196\n";
const std::string kImg = "image: ok.pgm\n";

TEST_F(MapErrors, ValidBaselineLoads) {
  EXPECT_NO_THROW(loadMap(write("good.yaml", kImg + kRes + kOrigin + kNeg + kThr)));
}

TEST_F(MapErrors, MissingYamlFile) {
  expectErrorAt(dir_ / "nope.yaml", MapErrorKind::kIo, {"does not exist"});
  expectErrorAt(dir_, MapErrorKind::kIo, {"not a regular file"});
}

TEST_F(MapErrors, YamlSyntaxError) {
  expectError(kImg + "resolution: [0.05\n" + kOrigin, MapErrorKind::kYamlSyntax,
              {"syntax error at line"});
  expectError("image: ok.pgm\n  resolution: : 0.05\n", MapErrorKind::kYamlSyntax, {"syntax"});
  expectError("", MapErrorKind::kYamlSyntax, {"empty document"});
  expectError("- a\n- b\n", MapErrorKind::kYamlSyntax, {"expected a mapping"});
  expectError("just text\n", MapErrorKind::kYamlSyntax, {"expected a mapping"});
}

TEST_F(MapErrors, MissingRequiredKeys) {
  expectError(kRes + kOrigin + kNeg + kThr, MapErrorKind::kMissingKey, {"'image'", "missing"});
  expectError(kImg + kOrigin + kNeg + kThr, MapErrorKind::kMissingKey, {"'resolution'", "missing"});
  expectError(kImg + kRes + kNeg + kThr, MapErrorKind::kMissingKey, {"'origin'", "missing"});
  expectError(kImg + kRes + kOrigin + kThr, MapErrorKind::kMissingKey, {"'negate'"});
  expectError(kImg + kRes + kOrigin + kNeg + "free_thresh: 0.196\n", MapErrorKind::kMissingKey,
              {"'occupied_thresh'"});
  expectError(kImg + kRes + kOrigin + kNeg + "occupied_thresh: 0.65\n", MapErrorKind::kMissingKey,
              {"'free_thresh'"});
  expectError("image:\n" + kRes + kOrigin + kNeg + kThr, MapErrorKind::kBadValue,
              {"'image'", "no value"});
  expectError("image: ''\n" + kRes + kOrigin + kNeg + kThr, MapErrorKind::kBadValue,
              {"'image'", "empty"});
}

TEST_F(MapErrors, WrongTypes) {
  expectError(kImg + "resolution: fine\n" + kOrigin + kNeg + kThr, MapErrorKind::kBadValue,
              {"'resolution'", "must be a number", "'fine'"});
  expectError(kImg + "resolution: [0.05]\n" + kOrigin + kNeg + kThr, MapErrorKind::kBadValue,
              {"'resolution'", "a sequence"});
  expectError(kImg + "resolution: .nan\n" + kOrigin + kNeg + kThr, MapErrorKind::kBadValue,
              {"'resolution'", "finite"});
  expectError("image: [a, b]\n" + kRes + kOrigin + kNeg + kThr, MapErrorKind::kBadValue,
              {"'image'", "must be a string"});
  expectError(kImg + kRes + kOrigin + "negate: 2\n" + kThr, MapErrorKind::kBadValue,
              {"'negate'", "0, 1, true or false", "'2'"});
  expectError(kImg + kRes + kOrigin + "negate: maybe\n" + kThr, MapErrorKind::kBadValue,
              {"'negate'"});
  expectError(kImg + kRes + kOrigin + kNeg + "occupied_thresh: high\nfree_thresh: 0.1\n",
              MapErrorKind::kBadValue, {"'occupied_thresh'", "must be a number"});
  expectError(kImg + kRes + kOrigin + kNeg + kThr + "mode: {a: 1}\n", MapErrorKind::kBadValue,
              {"'mode'", "must be a string"});
}

TEST_F(MapErrors, ResolutionMustBePositive) {
  expectError(kImg + "resolution: 0\n" + kOrigin + kNeg + kThr, MapErrorKind::kBadValue,
              {"'resolution'", "> 0"});
  expectError(kImg + "resolution: -0.05\n" + kOrigin + kNeg + kThr, MapErrorKind::kBadValue,
              {"'resolution'", "-0.05"});
}

TEST_F(MapErrors, OriginMustBeThreeNumbers) {
  expectError(kImg + kRes + "origin: [0.0, 0.0]\n" + kNeg + kThr, MapErrorKind::kBadValue,
              {"'origin'", "3 numbers", "got 2 elements"});
  expectError(kImg + kRes + "origin: [0, 0, 0, 0]\n" + kNeg + kThr, MapErrorKind::kBadValue,
              {"'origin'", "got 4 elements"});
  expectError(kImg + kRes + "origin: 0.0\n" + kNeg + kThr, MapErrorKind::kBadValue,
              {"'origin'", "got '0.0'"});
  expectError(kImg + kRes + "origin: [0, north, 0]\n" + kNeg + kThr, MapErrorKind::kBadValue,
              {"'origin'", "'north'"});
  expectError(kImg + kRes + "origin: {x: 1, y: 2, yaw: 0}\n" + kNeg + kThr, MapErrorKind::kBadValue,
              {"'origin'", "a mapping"});
}

TEST_F(MapErrors, ThresholdsOutOfRangeOrCrossed) {
  expectError(kImg + kRes + kOrigin + kNeg + "occupied_thresh: 1.5\nfree_thresh: 0.2\n",
              MapErrorKind::kBadValue, {"'occupied_thresh'", "[0, 1]", "1.5"});
  expectError(kImg + kRes + kOrigin + kNeg + "occupied_thresh: 0.65\nfree_thresh: -0.1\n",
              MapErrorKind::kBadValue, {"'free_thresh'", "[0, 1]"});
  expectError(kImg + kRes + kOrigin + kNeg + "occupied_thresh: 0.4\nfree_thresh: 0.6\n",
              MapErrorKind::kBadValue, {"'free_thresh'", "smaller than", "'occupied_thresh'"});
  expectError(kImg + kRes + kOrigin + kNeg + "occupied_thresh: 0.5\nfree_thresh: 0.5\n",
              MapErrorKind::kBadValue, {"smaller than"});
}

TEST_F(MapErrors, UnknownMode) {
  expectError(kImg + kRes + kOrigin + kNeg + kThr + "mode: fancy\n", MapErrorKind::kBadValue,
              {"'mode'", "trinary, scale or raw", "'fancy'"});
}

TEST_F(MapErrors, ImageMissingOrNotAFile) {
  expectError("image: missing.pgm\n" + kRes + kOrigin + kNeg + kThr, MapErrorKind::kIo,
              {"'image'", "missing.pgm", "does not exist"});
  std::filesystem::create_directories(dir_ / "adir");
  expectError("image: adir\n" + kRes + kOrigin + kNeg + kThr, MapErrorKind::kIo,
              {"adir", "not a regular file"});
}

TEST_F(MapErrors, YamlThatIsNotARegularFile) {
  expectErrorAt("/dev/zero", MapErrorKind::kIo, {"map YAML '/dev/zero' is a character device"});
  const auto fifo = dir_ / "fifo.yaml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  expectErrorAt(fifo, MapErrorKind::kIo, {"is a FIFO, not a regular file"});  // and no blocking
}

// The image is read with the same checks: a device or a FIFO is refused, not read.
TEST_F(MapErrors, ImageThatIsNotARegularFile) {
  expectError("image: /dev/zero\n" + kRes + kOrigin + kNeg + kThr, MapErrorKind::kIo,
              {"key 'image'", "image file '/dev/zero' is a character device, not a regular file"});
  ASSERT_EQ(::mkfifo((dir_ / "fifo.pgm").c_str(), 0600), 0);
  expectError("image: fifo.pgm\n" + kRes + kOrigin + kNeg + kThr, MapErrorKind::kIo,
              {"key 'image'", "fifo.pgm' is a FIFO, not a regular file"});
}

TEST_F(MapErrors, YamlOverTheSizeLimit) {
  // A valid map YAML padded with a comment to one byte over the limit.
  std::string text = kImg + kRes + kOrigin + kNeg + kThr + "#";
  text += std::string(files::kMaxMapYamlBytes + 1 - text.size(), ' ');
  expectError(text, MapErrorKind::kIo, {"is 1048577 bytes, more than the limit of 1 MiB"});
}

TEST_F(MapErrors, ImageOverTheSizeLimit) {
  // A valid PGM, extended (sparse) to one byte over the limit: refused before decoding.
  std::filesystem::resize_file(write("big.pgm", pgmRow({0, 128, 255})),
                               files::kMaxMapImageBytes + 1);
  expectError("image: big.pgm\n" + kRes + kOrigin + kNeg + kThr, MapErrorKind::kBadImage,
              {"key 'image'", "big.pgm' is 134217729 bytes, more than the limit of 128 MiB"});
}

TEST_F(MapErrors, CorruptImages) {
  const std::string rest = kRes + kOrigin + kNeg + kThr;
  expectErrorAt(dataDir() / "truncated_p5.yaml", MapErrorKind::kBadImage,
                {"truncated_p5.pgm", "truncated pixel data", "4x3", "12 bytes, file has 7"});
  write("magic.pgm", "P7\n1 1\n255\n\x01");
  expectError("image: magic.pgm\n" + rest, MapErrorKind::kBadImage, {"magic.pgm", "bad magic"});
  write("maxval0.pgm", "P2\n2 1\n0\n0 0\n");
  expectError("image: maxval0.pgm\n" + rest, MapErrorKind::kBadImage, {"maxval0.pgm", "maxval 0"});
  write("short.pgm", "P2\n3 2\n255\n1 2 3 4 5\n");
  expectError("image: short.pgm\n" + rest, MapErrorKind::kBadImage, {"short.pgm", "found 5"});
  write("long.pgm", "P5\n1 1\n255\nxyz");
  expectError("image: long.pgm\n" + rest, MapErrorKind::kBadImage, {"long.pgm", "extra data"});
  write("empty.png", "");
  expectError("image: empty.png\n" + rest, MapErrorKind::kBadImage, {"empty.png", "empty"});
  write("garbage.png", "\x89PNG\r\n\x1a\n this is not a png at all, not even close........");
  expectError("image: garbage.png\n" + rest, MapErrorKind::kBadImage, {"garbage.png"});
  write("text.bmp", "hello");
  expectError("image: text.bmp\n" + rest, MapErrorKind::kBadImage,
              {"text.bmp", "corrupt or in an unsupported format"});
}

TEST_F(MapErrors, OversizedPngHeaderIsRejectedBeforeDecoding) {
  // Valid signature and IHDR claiming 100000 x 100000 pixels.
  std::string png("\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR\0\x01\x86\xa0\0\x01\x86\xa0\x08\x00\0\0\0", 29);
  png += std::string(8, '\0');
  write("huge.png", png);
  expectError("image: huge.png\n" + kRes + kOrigin + kNeg + kThr, MapErrorKind::kBadImage,
              {"huge.png", "100000x100000"});
  // Each side under the limit, but 361 M pixels: refused before the decoder allocates 2.9 GB.
  std::string wide("\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR\0\0\x4a\x38\0\0\x4a\x38\x10\x06\0\0\0", 29);
  wide += std::string(8, '\0');
  write("wide.png", wide);
  expectError("image: wide.png\n" + kRes + kOrigin + kNeg + kThr, MapErrorKind::kBadImage,
              {"wide.png", "19000x19000 is more than 160000000 pixels"});
}

TEST_F(MapErrors, TruncatedPng) {
  const std::vector<std::uint8_t> full = [&] {
    std::ifstream in(dataDir() / "alpha_grey.png", std::ios::binary);
    return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), {});
  }();
  ASSERT_GT(full.size(), 40u);
  for (std::size_t n : {full.size() - 13, std::size_t{40}, std::size_t{20}, std::size_t{9}}) {
    writeBytes("cut.png",
               std::vector<std::uint8_t>(full.begin(), full.begin() + static_cast<long>(n)));
    expectError("image: cut.png\n" + kRes + kOrigin + kNeg + kThr, MapErrorKind::kBadImage,
                {"cut.png"});
  }
}

// Random YAML text either loads or throws MapError; nothing else escapes, nothing crashes.
TEST_F(MapErrors, GarbageYamlOnlyThrowsMapError) {
  const std::string good = kImg + kRes + kOrigin + kNeg + kThr;
  std::mt19937 rng(99);
  const std::string alphabet = "abc:[]{},-#&*!|>'\"%@` \n\t0123456789.";
  for (int i = 0; i < 2000; ++i) {
    std::string text = good;
    for (int e = 0; e < 3; ++e) {
      text[rng() % text.size()] = alphabet[rng() % alphabet.size()];
    }
    const auto path = write("fuzz.yaml", text);
    try {
      loadMap(path);
    } catch (const MapError&) {
    } catch (const std::exception& e) {
      ADD_FAILURE() << "non-MapError " << e.what() << " for:\n" << text;
    }
  }
}

}  // namespace
}  // namespace amr::maps
