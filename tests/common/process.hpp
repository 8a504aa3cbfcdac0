// Test helpers: run node executables as child processes with their output captured, and give
// each test process its own DDS domain so parallel tests never see each other's traffic.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace amr::test {

inline std::string binDir() {
  return AMR_BIN_DIR;
}
inline std::string sourceDir() {
  return AMR_SOURCE_DIR;
}

// A domain id unique to this test process, exported as ROS_DOMAIN_ID for children too. The pid
// alone collides (two of ctest -j's processes share pid % 230 now and then, and then one test sees
// the other's /cmd_vel), so the id is claimed with a lock file held until the process ends;
// starting from pid % 230 keeps the search short.
inline uint32_t useOwnDomain() {
  static const uint32_t id = [] {
    constexpr uint32_t kDomains = 230;  // 1..230: Cyclone's port mapping allows up to 232
    const uint32_t start = static_cast<uint32_t>(::getpid()) % kDomains;
    for (uint32_t k = 0; k < kDomains; ++k) {
      const uint32_t candidate = 1 + (start + k) % kDomains;
      const std::string path = "/tmp/amr_test_domain_" + std::to_string(candidate) + ".lock";
      const int fd = ::open(path.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0666);
      if (fd < 0) continue;
      if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return candidate;  // fd stays open: the claim
      ::close(fd);
    }
    return 1 + start;  // every lock taken (or /tmp unwritable): the pid's, as before
  }();
  ::setenv("ROS_DOMAIN_ID", std::to_string(id).c_str(), 1);
  ::unsetenv("CYCLONEDDS_URI");  // the runtime's loopback configuration
  return id;
}

// A name unique to this test process (topics, files).
inline std::string unique(const std::string& base) {
  return base + "_" + std::to_string(::getpid());
}

class ChildProcess {
 public:
  ChildProcess(const std::string& path, const std::vector<std::string>& args) {
    char tmpl[] = "/tmp/amr_test_out_XXXXXX";
    const int fd = ::mkstemp(tmpl);
    output_path_ = tmpl;
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      ::close(fd);
      std::vector<char*> argv;
      argv.push_back(const_cast<char*>(path.c_str()));
      for (const auto& a : args)
        argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      ::execv(path.c_str(), argv.data());
      ::_exit(127);
    }
    ::close(fd);
  }
  ~ChildProcess() {
    if (!exited_) {
      ::kill(pid_, SIGKILL);
      int st = 0;
      ::waitpid(pid_, &st, 0);
    }
    ::unlink(output_path_.c_str());
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  void signal(int sig) { ::kill(pid_, sig); }

  // True when the process ended by a signal it did not handle (wait() then says 128 + N too).
  bool killedBySignal() const { return killed_by_signal_; }
  // Exit code (or 128 + signal) once the process ended within `timeout`, else nullopt.
  std::optional<int> wait(std::chrono::milliseconds timeout) {
    if (exited_) return code_;
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (true) {
      int st = 0;
      const pid_t r = ::waitpid(pid_, &st, WNOHANG);
      if (r == pid_) {
        exited_ = true;
        code_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
        killed_by_signal_ = WIFSIGNALED(st);
        return code_;
      }
      if (std::chrono::steady_clock::now() >= end) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }

  std::string output() const {
    std::ifstream in(output_path_);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

  // Waits until the output contains `text`.
  bool waitForOutput(const std::string& text, std::chrono::milliseconds timeout) const {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      if (output().find(text) != std::string::npos) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }

 private:
  pid_t pid_ = -1;
  bool exited_ = false;
  int code_ = -1;
  bool killed_by_signal_ = false;
  std::string output_path_;
};

struct CommandResult {
  int code = -1;
  std::string output;
};

inline CommandResult runCommand(const std::string& path, const std::vector<std::string>& args,
                                std::chrono::milliseconds timeout = std::chrono::seconds(30)) {
  ChildProcess p(path, args);
  const auto code = p.wait(timeout);
  return CommandResult{code.value_or(-1), p.output()};
}

}  // namespace amr::test
