// Recorded depth frames: PGM and raw files, schedule from the given times, bad frames counted.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "amr/camera_io/file_depth_source.hpp"
#include "amr/files/limits.hpp"
#include "fixture.hpp"

namespace {

using amr::camera_io::DepthFrame;
using amr::camera_io::FileDepthSource;
using amr::camera_io::FrameStatus;
using amr::camera_io::ReadContext;
using amr::camera_io::test::TempDir;
using amr::camera_io::test::writeBytes;

std::vector<std::uint16_t> pixels(std::uint32_t w, std::uint32_t h, std::uint16_t seed) {
  std::vector<std::uint16_t> p(static_cast<std::size_t>(w) * h);
  for (std::size_t i = 0; i < p.size(); ++i)
    p[i] = static_cast<std::uint16_t>(seed + 257 * i);  // both bytes vary
  return p;
}

std::vector<std::uint8_t> rawLittleEndian(const std::vector<std::uint16_t>& p) {
  std::vector<std::uint8_t> b;
  for (std::uint16_t v : p) {
    b.push_back(static_cast<std::uint8_t>(v & 0xff));
    b.push_back(static_cast<std::uint8_t>(v >> 8));
  }
  return b;
}

ReadContext at(std::int64_t ns) {
  ReadContext c;
  c.now_ns = ns;
  return c;
}

TEST(FileDepthSource, PgmRoundTripAndHeaderErrors) {
  const auto p = pixels(5, 3, 40000);
  const auto bytes = amr::camera_io::encodePgm16(5, 3, p);
  // Header then big-endian samples.
  EXPECT_EQ(std::string(bytes.begin(), bytes.begin() + 13), "P5\n5 3\n65535\n");
  EXPECT_EQ(bytes[13], p[0] >> 8);
  EXPECT_EQ(bytes[14], p[0] & 0xff);
  std::uint32_t w = 0;
  std::uint32_t h = 0;
  std::vector<std::uint16_t> back;
  std::string error;
  ASSERT_TRUE(amr::camera_io::decodePgm16(bytes, w, h, back, error)) << error;
  EXPECT_EQ(w, 5u);
  EXPECT_EQ(h, 3u);
  EXPECT_EQ(back, p);

  const std::string eight_bit = "P5 2 1 255\n\x01\x02";
  EXPECT_FALSE(
      amr::camera_io::decodePgm16({eight_bit.begin(), eight_bit.end()}, w, h, back, error));
  EXPECT_NE(error.find("not 16 bit"), std::string::npos) << error;
  auto truncated = bytes;
  truncated.resize(truncated.size() - 1);
  EXPECT_FALSE(amr::camera_io::decodePgm16(truncated, w, h, back, error));
  EXPECT_NE(error.find("truncated"), std::string::npos) << error;
  const std::string ascii = "P2 2 1 65535\n1 2\n";
  EXPECT_FALSE(amr::camera_io::decodePgm16({ascii.begin(), ascii.end()}, w, h, back, error));
  const std::string commented = "P5\n# recorded\n2 1\n# max\n65535\n\x01\x02\x03\x04";
  ASSERT_TRUE(amr::camera_io::decodePgm16({commented.begin(), commented.end()}, w, h, back, error));
  EXPECT_EQ(back, (std::vector<std::uint16_t>{0x0102, 0x0304}));
}

TEST(FileDepthSource, DirectoryOfFramesPlaysInNameOrderAtTheConfiguredRate) {
  TempDir dir("file_dir");
  const auto a = pixels(4, 2, 1);
  const auto b = pixels(4, 2, 500);
  writeBytes(dir / "frame_000.pgm", amr::camera_io::encodePgm16(4, 2, a));
  writeBytes(dir / "frame_001.raw", rawLittleEndian(b));
  auto source = FileDepthSource::open({dir.path(), 4, 2, 10.0, false});
  ASSERT_TRUE(source) << source.error().message();
  auto& s = *source.value();
  EXPECT_EQ(s.frameCount(), 2u);
  DepthFrame f;
  const std::int64_t t0 = 5'000'000'000;
  ASSERT_EQ(s.next(at(t0), f), FrameStatus::Frame);
  EXPECT_EQ(f.depth, a);
  EXPECT_EQ(f.width, 4u);
  EXPECT_EQ(f.height, 2u);
  EXPECT_EQ(f.stamp_ns, t0);
  EXPECT_EQ(f.sequence, 0u);
  EXPECT_EQ(s.next(at(t0 + 99'000'000), f), FrameStatus::NotYet);
  ASSERT_EQ(s.next(at(t0 + 100'000'000), f), FrameStatus::Frame);
  EXPECT_EQ(f.depth, b);
  EXPECT_EQ(f.stamp_ns, t0 + 100'000'000);
  EXPECT_EQ(f.sequence, 1u);
  EXPECT_EQ(s.next(at(t0 + 200'000'000), f), FrameStatus::EndOfStream);
  EXPECT_EQ(s.counters().frames, 2u);
  EXPECT_EQ(s.counters().rejected, 0u);
}

TEST(FileDepthSource, RawFileOfFramesLoopsAndRejectsATrailingPartialFrame) {
  TempDir dir("file_raw");
  auto bytes = rawLittleEndian(pixels(3, 2, 7));
  const auto second = rawLittleEndian(pixels(3, 2, 9));
  bytes.insert(bytes.end(), second.begin(), second.end());
  bytes.push_back(0xAA);  // partial third frame
  writeBytes(dir / "frames.bin", bytes);
  auto source = FileDepthSource::open({dir / "frames.bin", 3, 2, 30.0, true});
  ASSERT_TRUE(source) << source.error().message();
  auto& s = *source.value();
  EXPECT_EQ(s.frameCount(), 3u);
  DepthFrame f;
  std::int64_t t = 0;
  const std::int64_t period = static_cast<std::int64_t>(1e9 / 30.0);
  ASSERT_EQ(s.next(at(t), f), FrameStatus::Frame);
  EXPECT_EQ(f.depth, pixels(3, 2, 7));
  ASSERT_EQ(s.next(at(t += period), f), FrameStatus::Frame);
  EXPECT_EQ(f.depth, pixels(3, 2, 9));
  EXPECT_EQ(s.next(at(t += period), f), FrameStatus::Rejected);
  EXPECT_EQ(s.counters().rejected, 1u);
  EXPECT_NE(s.counters().last_error.find("1 bytes"), std::string::npos) << s.counters().last_error;
  ASSERT_EQ(s.next(at(t += period), f), FrameStatus::Frame);  // looped
  EXPECT_EQ(f.depth, pixels(3, 2, 7));
}

TEST(FileDepthSource, WrongSizedPgmIsRejectedAndPlaybackGoesOn) {
  TempDir dir("file_wrong");
  writeBytes(dir / "a.pgm", amr::camera_io::encodePgm16(5, 2, pixels(5, 2, 1)));
  writeBytes(dir / "b.pgm", amr::camera_io::encodePgm16(4, 2, pixels(4, 2, 1)));
  writeBytes(dir / "c.pgm", {'P', '5', 'x'});
  auto source = FileDepthSource::open({dir.path(), 4, 2, 10.0, false});
  ASSERT_TRUE(source);
  auto& s = *source.value();
  DepthFrame f;
  EXPECT_EQ(s.next(at(0), f), FrameStatus::Rejected);
  EXPECT_NE(s.counters().last_error.find("5x2, expected 4x2"), std::string::npos);
  EXPECT_EQ(s.next(at(100'000'000), f), FrameStatus::Frame);
  EXPECT_EQ(s.next(at(200'000'000), f), FrameStatus::Rejected);
  EXPECT_NE(s.counters().last_error.find("bad PGM header"), std::string::npos);
  EXPECT_EQ(s.counters().rejected, 2u);
  EXPECT_EQ(s.counters().frames, 1u);
}

// A PGM frame is read with a limit from the configured size: a huge file is rejected, not read.
TEST(FileDepthSource, PgmFarLargerThanAFrameIsRejectedUnread) {
  TempDir dir("file_huge_pgm");
  writeBytes(dir / "a.pgm", amr::camera_io::encodePgm16(4, 2, pixels(4, 2, 1)));
  std::filesystem::resize_file(dir / "a.pgm",
                               2 * 4 * 2 + amr::files::kDepthPgmHeaderAllowanceBytes + 1);
  writeBytes(dir / "b.pgm", amr::camera_io::encodePgm16(4, 2, pixels(4, 2, 3)));
  auto source = FileDepthSource::open({dir.path(), 4, 2, 10.0, false});
  ASSERT_TRUE(source);
  auto& s = *source.value();
  DepthFrame f;
  EXPECT_EQ(s.next(at(0), f), FrameStatus::Rejected);
  EXPECT_NE(s.counters().last_error.find("a.pgm' is 4113 bytes, more than the limit of 4112 bytes"),
            std::string::npos)
      << s.counters().last_error;
  ASSERT_EQ(s.next(at(100'000'000), f), FrameStatus::Frame);
  EXPECT_EQ(f.depth, pixels(4, 2, 3));
}

TEST(FileDepthSource, AStallRestartsTheScheduleInsteadOfBursting) {
  TempDir dir("file_stall");
  writeBytes(dir / "a.raw", rawLittleEndian(pixels(2, 2, 1)));
  auto source = FileDepthSource::open({dir.path(), 2, 2, 10.0, true});
  ASSERT_TRUE(source);
  auto& s = *source.value();
  DepthFrame f;
  ASSERT_EQ(s.next(at(0), f), FrameStatus::Frame);
  ASSERT_EQ(s.next(at(1'000'000'000), f), FrameStatus::Frame);  // 1 s late
  EXPECT_EQ(f.stamp_ns, 1'000'000'000);
  EXPECT_EQ(s.next(at(1'050'000'000), f), FrameStatus::NotYet);
  EXPECT_EQ(s.next(at(1'100'000'000), f), FrameStatus::Frame);
}

TEST(FileDepthSource, MissingOrEmptyPathFailsToOpen) {
  TempDir dir("file_empty");
  auto missing = FileDepthSource::open({dir / "nothing", 4, 2, 10.0, true});
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message().find("nothing"), std::string::npos);
  auto empty = FileDepthSource::open({dir.path(), 4, 2, 10.0, true});
  ASSERT_FALSE(empty);
  EXPECT_NE(empty.error().message().find("no frames"), std::string::npos);
  EXPECT_FALSE(FileDepthSource::open({dir.path(), 0, 2, 10.0, true}));
}

}  // namespace
