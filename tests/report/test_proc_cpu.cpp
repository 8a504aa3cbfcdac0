// /proc/<pid>/stat parsing and the CPU figure: synthetic stat files under a fake proc root, and
// this process's own entry.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include "amr/report/proc_cpu.hpp"

namespace ar = amr::report;
namespace fs = std::filesystem;

namespace {

// Fields 1 .. 17 of proc(5) with the given comm, ppid, utime and stime.
std::string statLine(int pid, const std::string& comm, int ppid, unsigned utime, unsigned stime) {
  return std::to_string(pid) + " (" + comm + ") S " + std::to_string(ppid) +
         " 100 100 0 -1 4194560 500 0 0 0 " + std::to_string(utime) + " " + std::to_string(stime) +
         " 0 0 20 0 1 0 12345 1000000 200\n";
}

class FakeProc : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("amr_fake_proc_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }
  void write(int pid, const std::string& line) {
    fs::create_directories(root_ / std::to_string(pid));
    std::ofstream(root_ / std::to_string(pid) / "stat") << line;
  }
  fs::path root_;
};

}  // namespace

TEST(ProcStat, ParsesTheFieldsAfterTheLastParenthesis) {
  const auto s = ar::parseProcStat(statLine(4242, "amr_planner", 77, 1500, 250));
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->pid, 4242);
  EXPECT_EQ(s->comm, "amr_planner");
  EXPECT_EQ(s->ppid, 77);
  EXPECT_EQ(s->utime_ticks, 1500u);
  EXPECT_EQ(s->stime_ticks, 250u);
  EXPECT_EQ(s->cpuTicks(), 1750u);
  // A comm with spaces and parentheses does not shift the fields.
  const auto odd = ar::parseProcStat(statLine(9, "a) (b c", 1, 7, 8));
  ASSERT_TRUE(odd.has_value());
  EXPECT_EQ(odd->comm, "a) (b c");
  EXPECT_EQ(odd->ppid, 1);
  EXPECT_EQ(odd->cpuTicks(), 15u);
}

TEST(ProcStat, RefusesWhatIsNotAStatLine) {
  EXPECT_FALSE(ar::parseProcStat("").has_value());
  EXPECT_FALSE(ar::parseProcStat("12 (x) S 1 2 3").has_value());                        // too short
  EXPECT_FALSE(ar::parseProcStat("x (amr) S 1 2 3 4 5 6 7 8 9 10 11 12").has_value());  // pid
  EXPECT_FALSE(ar::parseProcStat("12 (amr) S 1 2 3 4 5 6 7 8 9 10 -5 12").has_value());  // utime
}

TEST(ProcStat, ThisProcess) {
  // Burn some CPU so utime + stime is above zero whatever the tick length.
  const auto start = std::chrono::steady_clock::now();
  volatile double x = 0.0;
  while (std::chrono::steady_clock::now() - start < std::chrono::milliseconds(50))
    x = x + 1.0;
  const auto s = ar::readProcStat(::getpid());
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->pid, ::getpid());
  EXPECT_EQ(s->ppid, ::getppid());
  EXPECT_EQ(s->comm, "test_report");
  EXPECT_GT(s->cpuTicks(), 0u);
  EXPECT_FALSE(ar::readProcStat(-1).has_value());
}

TEST_F(FakeProc, ChildrenOfAProcessAndTheirCpuPercent) {
  write(100, statLine(100, "amr", 1, 0, 0));
  write(101, statLine(101, "amr_simulator", 100, 1000, 100));
  write(102, statLine(102, "amr_planner", 100, 200, 50));
  write(103, statLine(103, "amr_controller", 100, 300, 0));
  write(200, statLine(200, "bash", 1, 5, 5));
  fs::create_directories(root_ / "self");  // not a pid
  std::ofstream(root_ / "uptime") << "1.0 2.0\n";
  const auto before = ar::childProcesses(100, root_);
  ASSERT_EQ(before.size(), 3u);
  EXPECT_EQ(before[0].comm, "amr_simulator");
  EXPECT_EQ(before[2].pid, 103);
  // 10 s later: the planner used 100 + 50 ticks, the controller 250; 104 started, 103 ended.
  write(102, statLine(102, "amr_planner", 100, 300, 100));
  write(103, statLine(103, "amr_controller", 100, 550, 0));
  write(104, statLine(104, "amr_late", 100, 10000, 0));
  const auto after = ar::childProcesses(100, root_);
  ASSERT_EQ(after.size(), 4u);
  std::vector<ar::ProcStat> nav_before(before.begin() + 1, before.end());
  // (150 + 250) ticks at 100 ticks/s = 4 s of CPU in 10 s: 40 %.
  EXPECT_DOUBLE_EQ(ar::cpuPercent(nav_before, after, 10.0, 100.0), 40.0);
  const std::vector<ar::ProcStat> without_controller = {after[1]};
  EXPECT_DOUBLE_EQ(ar::cpuPercent(nav_before, without_controller, 10.0, 100.0), 15.0);
  EXPECT_EQ(ar::cpuPercent(nav_before, after, 0.0, 100.0), 0.0);
  EXPECT_TRUE(ar::childProcesses(100, root_ / "missing").empty());
}
