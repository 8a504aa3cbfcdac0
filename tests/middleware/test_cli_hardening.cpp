// The `amr` CLI used carelessly: invalid names, rates, counts and timeouts are exit code 2 with a
// message naming the option, before anything starts; Ctrl-C is 130 with no false claim; the time
// a failed echo reports is the time it waited; unknown commands are named.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "process.hpp"

namespace {

using namespace std::chrono_literals;
using amr::test::ChildProcess;
using amr::test::runCommand;

std::string amrCli() {
  return amr::test::binDir() + "/amr";
}

struct BadCase {
  std::vector<std::string> args;
  std::string expected;  // part of the message
};

void expectUsageError(const BadCase& c) {
  std::string line;
  for (const auto& a : c.args)
    line += "'" + a + "' ";
  const auto r = runCommand(amrCli(), c.args, 20s);
  EXPECT_EQ(r.code, 2) << line << "\n" << r.output;
  EXPECT_NE(r.output.find(c.expected), std::string::npos) << line << "\n" << r.output;
  EXPECT_EQ(r.output.find("terminate called"), std::string::npos) << line << "\n" << r.output;
  EXPECT_EQ(r.output.find("publishing #"), std::string::npos) << "published anyway: " << line;
}

const std::string kTwist = "geometry_msgs/msg/Twist";

TEST(CliHardening, InvalidTopicNamesAreRejectedBeforeAnythingStarts) {
  amr::test::useOwnDomain();
  for (const std::string name : {"/a b", "", "//x", "/x/", "/1x", "/"}) {
    expectUsageError({{"topic", "pub", name, kTwist, "{}", "--once"}, "invalid topic name"});
    expectUsageError({{"topic", "echo", name, "--once"}, "invalid topic name"});
    expectUsageError({{"topic", "hz", name}, "invalid topic name"});
  }
}

TEST(CliHardening, NumericOptionsAreRangeChecked) {
  amr::test::useOwnDomain();
  const std::vector<BadCase> cases = {
      {{"topic", "pub", "/x", kTwist, "{}", "--rate", "-5"}, "--rate: '-5' is not a number"},
      {{"topic", "pub", "/x", kTwist, "{}", "--rate", "0"}, "--rate"},
      {{"topic", "pub", "/x", kTwist, "{}", "--rate", "nan"}, "--rate: 'nan'"},
      {{"topic", "pub", "/x", kTwist, "{}", "--rate", "inf"}, "--rate: 'inf'"},
      {{"topic", "pub", "/x", kTwist, "{}", "--times", "-1"}, "--times: '-1'"},
      {{"topic", "pub", "/x", kTwist, "{}", "--times", "1.5"}, "whole number"},
      {{"topic", "echo", "/x", "--timeout", "-1"}, "--timeout: '-1'"},
      {{"topic", "echo", "/x", "--timeout", "nan"}, "--timeout: 'nan'"},
      {{"topic", "echo", "/x", "--count", "-1"}, "--count: '-1'"},
      {{"topic", "hz", "/x", "--window", "1"}, "--window"},
      {{"topic", "hz", "/x", "--duration", "nan"}, "--duration"},
      {{"topic", "list", "--wait", "-1"}, "--wait"},
      {{"node", "list", "--wait", "nan"}, "--wait"},
      {{"launch", "x.yaml", "--grace", "-5"}, "--grace: '-5'"},
      {{"launch", "x.yaml", "--grace", "nan"}, "--grace: 'nan'"},
  };
  for (const auto& c : cases)
    expectUsageError(c);
}

TEST(CliHardening, UnknownCommandIsNamed) {
  expectUsageError({{"frobnicate"}, "unknown command 'frobnicate'"});
  expectUsageError({{"topic", "frob"}, "amr topic: unknown command 'frob'"});
  expectUsageError({{"emulate", "roomba"}, "unknown command 'roomba'"});
}

TEST(CliHardening, EchoTimeoutReportsTheTimeWaited) {
  amr::test::useOwnDomain();
  const auto start = std::chrono::steady_clock::now();
  const auto r = runCommand(amrCli(), {"topic", "echo", "/nonexistent", "--timeout", "1"}, 20s);
  const double took =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(r.code, 1) << r.output;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.output, m, std::regex(R"(waited ([0-9.]+) s)"))) << r.output;
  // The reported time is the time waited: at least the timeout, at most the command's run.
  const double reported = std::stod(m[1]);
  EXPECT_GE(reported, 0.95) << r.output;
  EXPECT_LE(reported, took + 0.05) << r.output;
}

TEST(CliHardening, CtrlCIsExit130WithNoFalseClaim) {
  amr::test::useOwnDomain();
  {
    ChildProcess echo(amrCli(), {"topic", "echo", "/nonexistent"});
    std::this_thread::sleep_for(1500ms);  // its handler is installed first thing
    echo.signal(SIGINT);
    const auto code = echo.wait(10s);
    ASSERT_TRUE(code) << echo.output();
    EXPECT_EQ(*code, 130) << echo.output();
    // 130 from the CLI's own exit, not from dying of the signal unhandled.
    EXPECT_FALSE(echo.killedBySignal()) << echo.output();
    EXPECT_EQ(echo.output().find("no publisher"), std::string::npos) << echo.output();
    EXPECT_EQ(echo.output().find("86400"), std::string::npos) << echo.output();
  }
  {
    ChildProcess pub(amrCli(), {"topic", "pub", "/cli_hardening", kTwist, "{}", "-r", "20"});
    ASSERT_TRUE(pub.waitForOutput("publishing #2", 20s)) << pub.output();
    pub.signal(SIGINT);
    const auto code = pub.wait(10s);
    ASSERT_TRUE(code) << pub.output();
    EXPECT_EQ(*code, 130) << pub.output();
    EXPECT_FALSE(pub.killedBySignal()) << pub.output();
  }
}

std::string readAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// `--link` replaces only a symlink to a pty (what an emulator made); a user's file survives.
TEST(CliHardening, EmulateRplidarNeverReplacesAUsersFile) {
  const std::string file = "/tmp/" + amr::test::unique("user_file") + ".txt";
  const std::string other_link = "/tmp/" + amr::test::unique("user_link");
  { std::ofstream(file) << "data\n"; }
  ASSERT_EQ(::symlink("/etc/hostname", other_link.c_str()), 0);
  for (const auto& path : {file, other_link}) {
    const auto r = runCommand(amrCli(), {"emulate", "rplidar", "--link", path, "--duration", "1"});
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("refusing to replace it"), std::string::npos) << r.output;
  }
  EXPECT_EQ(readAll(file), "data\n");
  std::array<char, 64> target{};
  ASSERT_GT(::readlink(other_link.c_str(), target.data(), target.size() - 1), 0);
  EXPECT_STREQ(target.data(), "/etc/hostname");
  ::unlink(file.c_str());
  ::unlink(other_link.c_str());
}

TEST(CliHardening, EmulateRplidarReplacesAStaleEmulatorLinkAndRemovesItsOwn) {
  const std::string link = "/tmp/" + amr::test::unique("stale_pty");
  ::unlink(link.c_str());
  ASSERT_EQ(::symlink("/dev/pts/999", link.c_str()), 0);  // left by a killed emulator
  const auto r = runCommand(
      amrCli(), {"emulate", "rplidar", "--link", link, "--duration", "0.5", "--report", "0"});
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("ready"), std::string::npos) << r.output;
  struct stat st {};
  EXPECT_NE(::lstat(link.c_str(), &st), 0) << "the emulator left its link behind";
}

TEST(CliHardening, EmulatorOptionsAreRangeChecked) {
  const std::string sock = "/tmp/" + amr::test::unique("hardening") + ".sock";
  const std::string link = "/tmp/" + amr::test::unique("hardening_link");
  const std::vector<BadCase> cases = {
      {{"emulate", "scout", "--socket", sock, "--duration", "-1"}, "--duration: '-1'"},
      {{"emulate", "scout", "--socket", sock, "--estop-at", "nan"}, "--estop-at: 'nan'"},
      {{"emulate", "scout", "--socket", sock, "--error-bits", "70000"}, "--error-bits"},
      {{"emulate", "scout", "--socket", sock, "--wheel-radius", "0"}, "--wheel-radius"},
      {{"emulate", "scout", "--socket", sock, "--report", "inf"}, "--report"},
      {{"emulate", "rplidar", "--link", link, "--duration", "-1"}, "--duration: '-1'"},
      {{"emulate", "rplidar", "--link", link, "--scan-rate", "nan"}, "--scan-rate"},
      {{"emulate", "rplidar", "--link", link, "--silent-at", "-2"}, "--silent-at"},
      {{"emulate", "rplidar", "--link", link, "--garbage-percent", "101"}, "--garbage-percent"},
  };
  for (const auto& c : cases)
    expectUsageError(c);
  struct stat st {};
  EXPECT_NE(::lstat(sock.c_str(), &st), 0) << "started anyway";
  EXPECT_NE(::lstat(link.c_str(), &st), 0) << "started anyway";
}

}  // namespace
