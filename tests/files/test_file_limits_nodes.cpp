// The executables given a file that is not a regular file, or too large: exit 2 with one message
// naming the file, promptly, and without reading it (issue 10, case 3). Each child runs with its
// address space limited and a watchdog, so a regression fails the test instead of eating memory.

#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "amr/files/limits.hpp"
#include "process.hpp"

namespace fs = std::filesystem;

namespace {

constexpr auto kWatchdog = std::chrono::seconds(10);

struct Outcome {
  std::optional<int> code;  // nullopt: still running at the watchdog (then killed)
  std::string output;
};

// Runs `exe args...` under `ulimit -v` (KiB; 0: no limit) and kills it after the watchdog.
Outcome run(const std::string& exe, const std::vector<std::string>& args,
            std::uint64_t address_space_kib = 1024 * 1024) {
  std::vector<std::string> sh_args = {
      "-c",
      address_space_kib ? "ulimit -v " + std::to_string(address_space_kib) + "; exec \"$0\" \"$@\""
                        : "exec \"$0\" \"$@\"",
      exe};
  sh_args.insert(sh_args.end(), args.begin(), args.end());
  amr::test::ChildProcess child("/bin/sh", sh_args);
  Outcome out;
  out.code = child.wait(kWatchdog);
  out.output = child.output();
  return out;  // ~ChildProcess kills a child that is still running
}

std::string bin(const std::string& name) {
  return amr::test::binDir() + "/" + name;
}

class FileLimitsNodes : public ::testing::Test {
 protected:
  void SetUp() override {
    amr::test::useOwnDomain();
    dir_ = fs::temp_directory_path() /
           ("amr_file_limits_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path write(const std::string& name, const std::string& text) const {
    fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  fs::path fifo(const std::string& name) const {
    fs::path p = dir_ / name;
    EXPECT_EQ(::mkfifo(p.c_str(), 0600), 0);
    return p;
  }
  // A file of `bytes` bytes that YAML reads as a comment.
  fs::path yamlOfSize(const std::string& name, std::uint64_t bytes) const {
    return write(name, "#" + std::string(bytes - 1, ' '));
  }
  fs::path dir_;
};

void expectUsageError(const Outcome& r, const std::string& message) {
  ASSERT_TRUE(r.code.has_value()) << "still running after the watchdog; output:\n" << r.output;
  EXPECT_EQ(*r.code, 2) << r.output;
  EXPECT_NE(r.output.find(message), std::string::npos) << "'" << message << "' not in:\n"
                                                       << r.output;
}

TEST_F(FileLimitsNodes, LaunchDevZeroExitsTwoAtOnce) {
  const auto start = std::chrono::steady_clock::now();
  const Outcome r = run(bin("amr"), {"launch", "/dev/zero"});
  expectUsageError(r,
                   "amr launch: /dev/zero: launch file is a character device, not a regular file");
  EXPECT_LT(std::chrono::steady_clock::now() - start, kWatchdog);
}

TEST_F(FileLimitsNodes, LaunchFifoDirectoryAndTooLarge) {
  const fs::path f = fifo("launch.yaml");
  expectUsageError(run(bin("amr"), {"launch", f.string()}),
                   f.string() + ": launch file is a FIFO, not a regular file");
  expectUsageError(run(bin("amr"), {"launch", dir_.string()}),
                   dir_.string() + ": launch file is a directory, not a regular file");
  const fs::path big = yamlOfSize("big.yaml", amr::files::kMaxLaunchFileBytes + 1);
  expectUsageError(run(bin("amr"), {"launch", big.string()}),
                   big.string() + ": launch file is 1048577 bytes, more than the limit of 1 MiB");
}

TEST_F(FileLimitsNodes, NodeParamsFileDevZero) {
  expectUsageError(run(bin("amr_scan_monitor"), {"--params-file", "/dev/zero"}),
                   "/dev/zero: parameter file is a character device, not a regular file");
}

TEST_F(FileLimitsNodes, NodeParamsFileDirectoryFifoAndTooLarge) {
  expectUsageError(run(bin("amr_scan_monitor"), {"--params-file", dir_.string()}),
                   dir_.string() + ": parameter file is a directory, not a regular file");
  const fs::path f = fifo("params.yaml");
  expectUsageError(run(bin("amr_scan_monitor"), {"--params-file", f.string()}),
                   f.string() + ": parameter file is a FIFO, not a regular file");
  const fs::path big = yamlOfSize("params.yaml.big", amr::files::kMaxParamsFileBytes + 1);
  expectUsageError(
      run(bin("amr_scan_monitor"), {"--params-file", big.string()}),
      big.string() + ": parameter file is 1048577 bytes, more than the limit of 1 MiB");
}

// The simulator reads a scenario, the map it names (YAML and image) and the URDF. Cyclone maps
// more than 1 GiB of address space, so these run without the address-space limit; the bounded
// reads are what keeps them small.
TEST_F(FileLimitsNodes, SimulatorScenarioFileDevZeroAndTooLarge) {
  expectUsageError(run(bin("amr_simulator"), {"--param", "scenario_file:=/dev/zero"}, 0),
                   "scenario_file: /dev/zero: <file>: scenario file is a character device");
  const fs::path big = yamlOfSize("scenario.yaml", amr::files::kMaxScenarioFileBytes + 1);
  expectUsageError(run(bin("amr_simulator"), {"--param", "scenario_file:=" + big.string()}, 0),
                   "scenario file is 1048577 bytes, more than the limit of 1 MiB");
}

TEST_F(FileLimitsNodes, SimulatorMapImageDevZeroOrFifo) {
  const std::string map_rest =
      "resolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.2\n";
  const std::string scenario_rest =
      "name: t\nstart: {x: 1.0, y: 1.0, yaw: 0.0}\ngoals: [{x: 2.0, y: 1.0}]\n";
  write("zero_map.yaml", "image: /dev/zero\n" + map_rest);
  const fs::path zero = write("zero.yaml", "map: zero_map.yaml\n" + scenario_rest);
  expectUsageError(run(bin("amr_simulator"), {"--param", "scenario_file:=" + zero.string()}, 0),
                   "image file '/dev/zero' is a character device, not a regular file");
  fifo("fifo.pgm");
  write("fifo_map.yaml", "image: fifo.pgm\n" + map_rest);
  const fs::path f = write("fifo.yaml", "map: fifo_map.yaml\n" + scenario_rest);
  expectUsageError(run(bin("amr_simulator"), {"--param", "scenario_file:=" + f.string()}, 0),
                   "fifo.pgm' is a FIFO, not a regular file");
}

TEST_F(FileLimitsNodes, UrdfDirectoryAndTooLarge) {
  expectUsageError(run(bin("amr_robot_state_publisher"),
                       {"--param", "robot_description_file:=" + dir_.string()}, 0),
                   "robot_description_file: " + dir_.string() +
                       ": URDF file is a directory, not a regular file");
  const fs::path big = write("big.urdf", std::string(amr::files::kMaxUrdfFileBytes + 1, ' '));
  expectUsageError(run(bin("amr_robot_state_publisher"),
                       {"--param", "robot_description_file:=" + big.string()}, 0),
                   "URDF file is 4194305 bytes, more than the limit of 4 MiB");
}

}  // namespace
