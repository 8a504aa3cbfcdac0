// The bounded reader: what it accepts, what it refuses, and that it never reads past the limit.

#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
#include <string>

#include <gtest/gtest.h>

#include "amr/files/limits.hpp"
#include "amr/files/read_file.hpp"

namespace fs = std::filesystem;
using amr::files::ReadErrorKind;
using amr::files::readFileBytes;
using amr::files::readTextFile;

namespace {

class ReadFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("amr_files_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path write(const std::string& name, const std::string& content) {
    fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << content;
    return p;
  }
  fs::path dir_;
};

TEST_F(ReadFile, RegularFileWholeContent) {
  const std::string content = std::string("a: 1\n\0b: 2\n", 11);
  const auto r = readTextFile(write("x.yaml", content), 100);
  ASSERT_TRUE(r.ok()) << r.error().reason;
  EXPECT_EQ(r.value(), content);
  const auto bytes = readFileBytes(dir_ / "x.yaml", 100);
  ASSERT_TRUE(bytes.ok());
  EXPECT_EQ(std::string(bytes.value().begin(), bytes.value().end()), content);
}

TEST_F(ReadFile, LargerThanOneChunk) {
  std::string content(200 * 1024 + 7, 'x');
  for (std::size_t i = 0; i < content.size(); ++i)
    content[i] = static_cast<char>('a' + i % 26);
  const auto r = readTextFile(write("big", content), content.size());
  ASSERT_TRUE(r.ok()) << r.error().reason;
  EXPECT_EQ(r.value(), content);
}

TEST_F(ReadFile, EmptyFile) {
  const auto r = readTextFile(write("empty", ""), 10);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.value(), "");
}

TEST_F(ReadFile, ExactlyAtTheLimit) {
  const auto r = readTextFile(write("ten", "0123456789"), 10);
  ASSERT_TRUE(r.ok()) << r.error().reason;
  EXPECT_EQ(r.value(), "0123456789");
}

TEST_F(ReadFile, OneByteOverTheLimit) {
  const fs::path p = write("eleven", "0123456789A");
  const auto r = readTextFile(p, 10);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ReadErrorKind::kTooLarge);
  EXPECT_EQ(r.error().path, p.string());
  EXPECT_EQ(r.error().message("parameter file"),
            "parameter file '" + p.string() + "' is 11 bytes, more than the limit of 10 bytes");
}

TEST_F(ReadFile, LimitInMessageHasUnits) {
  const fs::path p = write("mib", std::string(amr::files::kMaxParamsFileBytes + 1, ' '));
  const auto r = readTextFile(p, amr::files::kMaxParamsFileBytes);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().reason, "is 1048577 bytes, more than the limit of 1 MiB");
}

TEST_F(ReadFile, Directory) {
  const auto r = readTextFile(dir_, 100);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ReadErrorKind::kNotRegular);
  EXPECT_EQ(r.error().message("launch file"),
            "launch file '" + dir_.string() + "' is a directory, not a regular file");
}

TEST_F(ReadFile, FifoIsRefusedWithoutBlocking) {
  const fs::path p = dir_ / "fifo";
  ASSERT_EQ(::mkfifo(p.c_str(), 0600), 0) << std::strerror(errno);
  // No writer ever opens the FIFO: a reader that opened it would wait forever.
  auto result = std::async(std::launch::async, [&] { return readTextFile(p, 100); });
  ASSERT_EQ(result.wait_for(std::chrono::seconds(10)), std::future_status::ready)
      << "readTextFile blocked on a FIFO";
  const auto r = result.get();
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ReadErrorKind::kNotRegular);
  EXPECT_EQ(r.error().reason, "is a FIFO, not a regular file");
}

TEST_F(ReadFile, Socket) {
  const fs::path p = dir_ / "sock";
  const int s = ::socket(AF_UNIX, SOCK_STREAM, 0);
  ASSERT_GE(s, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  ASSERT_LT(p.string().size(), sizeof(addr.sun_path));
  std::strcpy(addr.sun_path, p.c_str());
  ASSERT_EQ(::bind(s, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)), 0);
  const auto r = readTextFile(p, 100);
  ::close(s);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().reason, "is a socket, not a regular file");
}

TEST(ReadFileDevices, DevZeroIsRefused) {
  const auto r = readTextFile("/dev/zero", amr::files::kMaxLaunchFileBytes);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ReadErrorKind::kNotRegular);
  EXPECT_EQ(r.error().message("launch file"),
            "launch file '/dev/zero' is a character device, not a regular file");
}

// procfs files are regular but report size 0: the content is accepted, and the read is bounded
// by the limit all the same, not by the reported size.
TEST(ReadFileDevices, ProcFileWithSizeZeroIsReadAndBounded) {
  struct stat st {};
  ASSERT_EQ(::stat("/proc/self/status", &st), 0);
  ASSERT_TRUE(S_ISREG(st.st_mode));
  ASSERT_EQ(st.st_size, 0);
  const auto r = readTextFile("/proc/self/status", 64 * 1024);
  ASSERT_TRUE(r.ok()) << r.error().reason;
  EXPECT_NE(r.value().find("Pid:"), std::string::npos);

  const auto small = readTextFile("/proc/self/status", 16);
  ASSERT_FALSE(small.ok());
  EXPECT_EQ(small.error().kind, ReadErrorKind::kTooLarge);
  EXPECT_EQ(small.error().reason, "has more than the limit of 16 bytes");
}

TEST_F(ReadFile, Nonexistent) {
  const fs::path p = dir_ / "nope.yaml";
  const auto r = readTextFile(p, 100);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ReadErrorKind::kNotFound);
  EXPECT_EQ(r.error().message("URDF file"), "URDF file '" + p.string() + "' does not exist");
  // A component of the path is a file, not a directory.
  const auto r2 = readTextFile(write("f", "x") / "child", 100);
  ASSERT_FALSE(r2.ok());
  EXPECT_EQ(r2.error().kind, ReadErrorKind::kNotFound);
}

TEST(ReadFileResult, MisuseThrows) {
  const auto r = readTextFile("/nonexistent/amr/x", 1);
  EXPECT_THROW((void)r.value(), std::logic_error);
  const auto ok = readTextFile("/proc/self/status", 1 << 20);
  ASSERT_TRUE(ok.ok());
  EXPECT_THROW((void)ok.error(), std::logic_error);
}

TEST(FormatByteCount, Units) {
  EXPECT_EQ(amr::files::formatByteCount(1), "1 byte");
  EXPECT_EQ(amr::files::formatByteCount(1000), "1000 bytes");
  EXPECT_EQ(amr::files::formatByteCount(4096), "4 KiB");
  EXPECT_EQ(amr::files::formatByteCount(amr::files::kMaxMapImageBytes), "128 MiB");
  EXPECT_EQ(amr::files::formatByteCount(3ULL << 30), "3 GiB");
}

}  // namespace
