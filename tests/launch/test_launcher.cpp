#include <amr/launch/launcher.hpp>

#include <gtest/gtest.h>

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <functional>
#include <future>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace al = amr::launch;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

namespace {

const std::string kChildDir = LAUNCH_TEST_CHILD_DIR;
const std::string kDataDir = std::string(AMR_SOURCE_DIR) + "/tests/data/launch";
constexpr auto kDeadline = 10s;  // generous: the machine may be loaded

struct Line {
  std::string label;
  al::OutputLine::Source source;
  std::string text;
  Clock::time_point at;
};

// Thread-safe sink; the test thread polls it while run() executes on another thread.
class Collector {
 public:
  void add(const al::OutputLine& l) {
    std::lock_guard lock(mutex_);
    lines_.push_back({std::string(l.label), l.source, std::string(l.text), Clock::now()});
  }
  std::vector<Line> lines() const {
    std::lock_guard lock(mutex_);
    return lines_;
  }
  std::vector<Line> matching(const std::string& label, const std::string& part) const {
    std::vector<Line> out;
    for (auto& l : lines()) {
      if (l.label == label && l.text.find(part) != std::string::npos) out.push_back(l);
    }
    return out;
  }
  bool has(const std::string& label, const std::string& part) const {
    return !matching(label, part).empty();
  }
  bool waitFor(const std::function<bool()>& pred) const {
    const auto until = Clock::now() + kDeadline;
    while (Clock::now() < until) {
      if (pred()) return true;
      std::this_thread::sleep_for(10ms);
    }
    return pred();
  }
  std::string dump() const {
    std::string s;
    for (auto& l : lines())
      s += "[" + l.label + "] " + l.text + "\n";
    return s;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<Line> lines_;
};

std::string uniqueMarker() {
  static int counter = 0;
  return "--marker=launchtest-" + std::to_string(getpid()) + "-" + std::to_string(++counter);
}

// Alive = exists and is not a zombie (a zombie reparented to init is gone for our purposes).
bool processAlive(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string content;
  if (!std::getline(stat, content)) return false;
  const auto paren = content.rfind(')');
  if (paren == std::string::npos || paren + 2 >= content.size()) return false;
  const char state = content[paren + 2];
  return state != 'Z' && state != 'X';
}

// Live processes whose command line contains `marker`.
std::vector<pid_t> processesWithMarker(const std::string& marker) {
  std::vector<pid_t> found;
  DIR* dir = opendir("/proc");
  if (!dir) return found;
  while (dirent* e = readdir(dir)) {
    const pid_t pid = static_cast<pid_t>(std::atoi(e->d_name));
    if (pid <= 0 || pid == getpid()) continue;
    std::ifstream in("/proc/" + std::to_string(pid) + "/cmdline", std::ios::binary);
    std::stringstream buf;
    buf << in.rdbuf();
    if (buf.str().find(marker) != std::string::npos && processAlive(pid)) found.push_back(pid);
  }
  closedir(dir);
  return found;
}

bool waitAllDead(const std::vector<pid_t>& pids, Clock::duration limit = kDeadline) {
  const auto until = Clock::now() + limit;
  for (;;) {
    bool any = false;
    for (pid_t p : pids)
      any = any || processAlive(p);
    if (!any) return true;
    if (Clock::now() >= until) return false;
    std::this_thread::sleep_for(20ms);
  }
}

std::string alivePids(const std::vector<pid_t>& pids) {
  std::string s;
  for (pid_t p : pids) {
    if (processAlive(p)) s += std::to_string(p) + " ";
  }
  return s.empty() ? "none alive" : "alive: " + s;
}

std::string processName(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/comm");
  std::string name;
  std::getline(in, name);
  return name;
}

// The guard's pid from the launcher's "guard process started (pid N)" line, -1 when absent.
pid_t guardPid(const std::string& log) {
  const std::string key = "guard process started (pid ";
  const auto at = log.find(key);
  return at == std::string::npos ? -1 : std::atoi(log.c_str() + at + key.size());
}

// Teardown for the tests that kill the launcher: whatever a failing test leaves behind (nodes and
// their children carry the marker; the guard has its own name) is SIGKILLed with its group.
struct Leftovers {
  std::string marker;
  pid_t guard = -1;
  ~Leftovers() {
    for (pid_t p : processesWithMarker(marker)) {
      const pid_t group = getpgid(p);
      if (group > 0 && group != getpgrp()) killpg(group, SIGKILL);
      kill(p, SIGKILL);
    }
    if (guard > 0 && processAlive(guard) && processName(guard) == "launch-guard") {
      kill(guard, SIGKILL);
    }
  }
};

// "started pid=N" and "grandchild=N" values printed by the helper.
std::vector<pid_t> printedPids(const Collector& c, const std::string& label) {
  std::vector<pid_t> pids;
  for (const auto& l : c.lines()) {
    if (l.label != label) continue;
    for (const char* key : {"started pid=", "grandchild="}) {
      if (l.text.rfind(key, 0) == 0) pids.push_back(std::atoi(l.text.c_str() + strlen(key)));
    }
  }
  return pids;
}

al::LaunchDescription describe(const std::string& yaml) {
  return al::parseLaunchString(yaml, "test.yaml", kDataDir);
}

al::LauncherOptions collectTo(Collector& c) {
  al::LauncherOptions opt;
  opt.exec_dir = kChildDir;
  opt.line_sink = [&c](const al::OutputLine& l) { c.add(l); };
  return opt;
}

// Runs the launcher on its own thread; stop() makes sure it ends even when a test fails.
struct Running {
  al::Launcher& launcher;
  std::future<int> result;
  explicit Running(al::Launcher& l)
      : launcher(l), result(std::async(std::launch::async, [&l] { return l.run(); })) {}
  int finish(bool request_stop = true) {
    if (request_stop) launcher.requestStop();
    if (result.wait_for(kDeadline) != std::future_status::ready) {
      ADD_FAILURE() << "run() did not return";
      launcher.requestStop();
    }
    return result.get();
  }
  ~Running() {
    if (result.valid()) {
      launcher.requestStop();
      launcher.requestStop();
      result.wait();
    }
  }
};

}  // namespace

TEST(Launcher, ThreeNodeGraphOutputAndArguments) {
  const std::string marker = uniqueMarker();
  Collector c;
  al::Launcher launcher(
      describe("nodes:\n"
               "  - executable: launch_test_child\n"
               "    name: alpha\n"
               "    namespace: /robot1\n"
               "    params_file: params/sim.yaml\n"
               "    parameters: {rate: 2.0, frames: [a, b]}\n"
               "    args: ['" +
               marker +
               "']\n"
               "    env: {CHILD_PRINT_ENV: AMR_TEST_VAR, AMR_TEST_VAR: hello}\n"
               "  - {executable: launch_test_child, name: beta, args: ['" +
               marker +
               "'], env: {CHILD_GRANDCHILD: 1}}\n"
               "  - executable: launch_test_child\n"
               "    name: gamma\n"
               "    args: ['" +
               marker +
               "']\n"
               "    env: {CHILD_EXIT_AFTER_MS: 50, CHILD_PARTIAL: tail-no-newline}\n"),
      collectTo(c));
  Running running(launcher);
  ASSERT_TRUE(c.waitFor([&] {
    return c.has("alpha", "ready") && c.has("beta", "ready") && c.has("launch", "node 'gamma'") &&
           c.has("launch", "exited with code 0");
  })) << c.dump();

  std::vector<std::string> alpha_argv;
  for (const auto& l : c.lines()) {
    if (l.label == "alpha" && l.text.rfind("argv[", 0) == 0 && l.text.rfind("argv[0]", 0) != 0) {
      alpha_argv.push_back(l.text);
    }
  }
  EXPECT_EQ(alpha_argv,
            (std::vector<std::string>{"argv[1]=--name", "argv[2]=alpha", "argv[3]=--namespace",
                                      "argv[4]=/robot1", "argv[5]=--params-file",
                                      "argv[6]=" + kDataDir + "/params/sim.yaml", "argv[7]=--param",
                                      "argv[8]=rate:=2.0", "argv[9]=--param",
                                      "argv[10]=frames:=[a, b]", "argv[11]=" + marker}));
  EXPECT_TRUE(c.has("alpha", "argv[0]=" + kChildDir + "/launch_test_child"));
  EXPECT_TRUE(c.has("alpha", "env AMR_TEST_VAR=hello"));
  EXPECT_EQ(c.matching("beta", "argv[").size(), 4u);  // argv0, --name, beta, marker
  EXPECT_TRUE(c.has("beta", "argv[2]=beta"));
  EXPECT_TRUE(c.has("gamma", "argv[2]=gamma"));
  const auto err_lines = c.matching("alpha", "to-stderr");
  ASSERT_EQ(err_lines.size(), 1u);
  EXPECT_EQ(err_lines[0].source, al::OutputLine::Source::kStderr);
  // The partial line comes out, and before the exit message.
  const auto lines = c.lines();
  std::size_t partial = lines.size(), exited = lines.size();
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].label == "gamma" && lines[i].text == "tail-no-newline") partial = i;
    if (lines[i].label == "launch" && lines[i].text.find("node 'gamma'") != std::string::npos &&
        lines[i].text.find("exited with code 0") != std::string::npos) {
      exited = i;
    }
  }
  EXPECT_LT(partial, exited) << c.dump();

  std::vector<pid_t> pids = printedPids(c, "alpha");
  for (pid_t p : printedPids(c, "beta"))
    pids.push_back(p);
  ASSERT_EQ(pids.size(), 3u) << c.dump();  // alpha, beta and beta's helper
  EXPECT_EQ(running.finish(), 0);
  // Direct children are reaped by then; the SIGKILLed helper dies asynchronously.
  EXPECT_FALSE(processAlive(pids[0]));
  EXPECT_FALSE(processAlive(pids[1]));
  EXPECT_TRUE(waitAllDead(pids));
  EXPECT_TRUE(waitAllDead(processesWithMarker(marker)));
  EXPECT_TRUE(c.has("alpha", "got SIGTERM"));
}

TEST(Launcher, StreamsOutputAndReturnsWhenAllNodesEnd) {
  std::ostringstream out, err;
  al::LauncherOptions opt;
  opt.exec_dir = kChildDir;
  opt.out = &out;
  opt.err = &err;
  al::Launcher launcher(describe("nodes:\n  - {executable: launch_test_child, name: solo, env: "
                                 "{CHILD_EXIT_AFTER_MS: 20, CHILD_EXIT_CODE: 4}}\n"),
                        opt);
  EXPECT_EQ(launcher.run(), 0);  // a non-required node's code does not end the launch
  EXPECT_NE(out.str().find("[solo] started pid="), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("[solo] argv[1]=--name\n"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("[launch] node 'solo' (pid "), std::string::npos) << out.str();
  EXPECT_NE(out.str().find(") exited with code 4\n"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("[launch] all nodes have ended"), std::string::npos) << out.str();
  EXPECT_NE(err.str().find("[solo] to-stderr pid="), std::string::npos) << err.str();
}

TEST(Launcher, ChildIgnoringSigtermIsKilledAfterGracePeriod) {
  Collector c;
  auto opt = collectTo(c);
  opt.grace_period_s = 0.3;
  al::Launcher launcher(
      describe("nodes:\n"
               "  - {executable: launch_test_child, name: stubborn, env: {CHILD_IGNORE_TERM: 1}}\n"
               "  - {executable: launch_test_child, name: polite}\n"
               "grace_period_s: 60\n"),  // the option wins
      opt);
  Running running(launcher);
  ASSERT_TRUE(c.waitFor([&] { return c.has("stubborn", "ready") && c.has("polite", "ready"); }));
  const auto pids = printedPids(c, "stubborn");
  const auto t0 = Clock::now();
  EXPECT_EQ(running.finish(), 0);
  EXPECT_GE(Clock::now() - t0, 250ms);
  EXPECT_TRUE(c.has("launch", "grace period over: sending SIGKILL to node 'stubborn'")) << c.dump();
  EXPECT_TRUE(c.has("launch", "killed by signal 9 (SIGKILL)")) << c.dump();
  EXPECT_FALSE(c.has("launch", "sending SIGKILL to node 'polite'")) << c.dump();
  EXPECT_TRUE(c.has("polite", "got SIGTERM"));
  for (pid_t p : pids)
    EXPECT_FALSE(processAlive(p));
}

TEST(Launcher, SecondStopRequestSkipsGracePeriod) {
  Collector c;
  auto opt = collectTo(c);
  opt.grace_period_s = 60;
  al::Launcher launcher(
      describe(
          "nodes:\n  - {executable: launch_test_child, name: s, env: {CHILD_IGNORE_TERM: 1}}\n"),
      opt);
  Running running(launcher);
  ASSERT_TRUE(c.waitFor([&] { return c.has("s", "ready"); }));
  launcher.requestStop();
  ASSERT_TRUE(c.waitFor([&] { return c.has("launch", "stopping 1 node(s)"); }));
  EXPECT_EQ(running.finish(), 0);
  EXPECT_TRUE(c.has("launch", "stop requested again: sending SIGKILL to node 's'")) << c.dump();
}

TEST(Launcher, RequiredNodeExitStopsEverything) {
  const std::string marker = uniqueMarker();
  Collector c;
  al::Launcher launcher(describe("nodes:\n"
                                 "  - {executable: launch_test_child, name: worker, args: ['" +
                                 marker +
                                 "'], env: {CHILD_GRANDCHILD: 1}}\n"
                                 "  - {executable: launch_test_child, name: req, required: true, "
                                 "env: {CHILD_EXIT_AFTER_MS: 300, CHILD_EXIT_CODE: 3}}\n"),
                        collectTo(c));
  Running running(launcher);
  EXPECT_EQ(running.finish(false), 3) << c.dump();
  EXPECT_TRUE(c.has("launch", "node 'req'")) << c.dump();
  EXPECT_TRUE(c.has("launch", "required node 'req' ended, stopping the launch")) << c.dump();
  EXPECT_TRUE(c.has("worker", "got SIGTERM")) << c.dump();
  const auto pids = printedPids(c, "worker");
  EXPECT_EQ(pids.size(), 2u);
  EXPECT_TRUE(waitAllDead(pids));
  EXPECT_TRUE(waitAllDead(processesWithMarker(marker)));
}

TEST(Launcher, RequiredNodeKilledBySignalGives128PlusSignal) {
  Collector c;
  al::Launcher launcher(
      describe("nodes:\n  - {executable: launch_test_child, name: r, required: true}\n"),
      collectTo(c));
  Running running(launcher);
  ASSERT_TRUE(c.waitFor([&] { return c.has("r", "ready"); }));
  const auto pids = printedPids(c, "r");
  ASSERT_EQ(pids.size(), 1u);
  kill(pids[0], SIGKILL);
  EXPECT_EQ(running.finish(false), 128 + SIGKILL);
}

TEST(Launcher, RespawnWithGrowingBackoff) {
  Collector c;
  auto opt = collectTo(c);
  opt.respawn_max_delay_s = 0.4;
  al::Launcher launcher(
      describe("nodes:\n"
               "  - {executable: launch_test_child, name: crash, respawn: true, "
               "respawn_delay_s: 0.1, env: {CHILD_EXIT_AFTER_MS: 0, CHILD_EXIT_CODE: 1}}\n"),
      opt);
  Running running(launcher);
  ASSERT_TRUE(c.waitFor([&] { return c.matching("crash", "started pid=").size() >= 5; }))
      << c.dump();
  EXPECT_EQ(running.finish(), 0);
  const auto respawns = c.matching("launch", "respawning node 'crash' in");
  ASSERT_GE(respawns.size(), 4u);
  const double expected[] = {0.1, 0.2, 0.4, 0.4};
  for (int k = 0; k < 4; ++k) {
    std::ostringstream text;
    text << "respawning node 'crash' in " << expected[k] << " s";
    EXPECT_EQ(respawns[k].text, text.str());
  }
  // Lower bounds only: on a loaded machine starts can only come later.
  const auto starts = c.matching("launch", "started node 'crash'");
  ASSERT_GE(starts.size(), 5u);
  for (int k = 0; k < 4; ++k) {
    EXPECT_GE(starts[k + 1].at - starts[k].at, std::chrono::duration<double>(expected[k] * 0.9))
        << k;
  }
  // The stop may catch the last instance before it crashes by itself.
  EXPECT_GE(c.matching("launch", "exited with code 1").size() + 1, starts.size());
}

TEST(Launcher, StartFailures) {
  Collector c;
  try {
    al::Launcher l(describe("nodes:\n  - {executable: no_such_node, name: ghost}\n"
                            "  - {executable: launch_test_child, params_file: missing.yaml}\n"),
                   collectTo(c));
    FAIL();
  } catch (const al::LaunchError& e) {
    const std::string msg = e.what();
    EXPECT_NE(
        msg.find("test.yaml:2: node '/ghost': executable 'no_such_node' not found in " + kChildDir),
        std::string::npos)
        << msg;
    EXPECT_NE(msg.find("test.yaml:3: node '/launch_test_child': params file '" + kDataDir +
                       "/missing.yaml' not found"),
              std::string::npos)
        << msg;
  }

  // Exists and is executable, but execve() fails: run() reports a start failure and the node
  // started before it is stopped again.
  char dir_template[] = "/tmp/launch_test_XXXXXX";
  ASSERT_NE(mkdtemp(dir_template), nullptr);
  const std::string script = std::string(dir_template) + "/bad_interp";
  std::ofstream(script) << "#!/nonexistent/interpreter\n";
  chmod(script.c_str(), 0755);
  al::Launcher launcher(describe("nodes:\n  - {executable: launch_test_child, name: good}\n"
                                 "  - {executable: " +
                                 script + ", name: bad}\n"),
                        collectTo(c));
  EXPECT_EQ(launcher.run(), al::kExitStartFailure);
  EXPECT_TRUE(c.has("launch", "failed to start node 'bad': execve failed: No such file"))
      << c.dump();
  EXPECT_TRUE(c.has("launch", "node 'good'")) << c.dump();
  for (pid_t p : printedPids(c, "good"))
    EXPECT_FALSE(processAlive(p));
  unlink(script.c_str());
  rmdir(dir_template);
}

TEST(Launcher, StopBeforeRunStartsNothing) {
  Collector c;
  al::Launcher launcher(describe("nodes:\n  - {executable: launch_test_child}\n"), collectTo(c));
  launcher.requestStop();
  EXPECT_EQ(launcher.run(), 0);
  EXPECT_TRUE(c.lines().empty()) << c.dump();
  EXPECT_THROW(launcher.run(), std::logic_error);
}

namespace {

// Runs a launcher in a forked process (its own signal disposition, killable as a whole); lines
// are written as "label|text" to a file the test polls.
struct ForkedLauncher {
  pid_t pid = -1;
  std::string log_path;

  explicit ForkedLauncher(const std::string& yaml, bool handle_signals) {
    char path[] = "/tmp/launch_test_log_XXXXXX";
    const int fd = mkstemp(path);
    log_path = path;
    pid = fork();
    if (pid == 0) {
      int code = 100;
      try {
        auto opt = al::LauncherOptions{};
        opt.exec_dir = kChildDir;
        opt.handle_signals = handle_signals;
        opt.line_sink = [fd](const al::OutputLine& l) {
          const std::string s = std::string(l.label) + "|" + std::string(l.text) + "\n";
          [[maybe_unused]] ssize_t n = write(fd, s.data(), s.size());
        };
        al::Launcher launcher(describe(yaml), opt);
        code = launcher.run();
      } catch (...) {
        code = 101;
      }
      _exit(code);
    }
    close(fd);
  }
  ~ForkedLauncher() {
    if (pid > 0) {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
    }
    unlink(log_path.c_str());
  }
  std::string log() const {
    std::ifstream in(log_path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  bool waitForText(const std::string& text) const {
    const auto until = Clock::now() + kDeadline;
    while (Clock::now() < until) {
      if (log().find(text) != std::string::npos) return true;
      std::this_thread::sleep_for(10ms);
    }
    return false;
  }
  std::vector<pid_t> printedPids() const {
    std::vector<pid_t> pids;
    std::istringstream in(log());
    std::string line;
    while (std::getline(in, line)) {
      const auto bar = line.find('|');
      if (bar == std::string::npos) continue;
      const std::string text = line.substr(bar + 1);
      for (const char* key : {"started pid=", "grandchild="}) {
        if (text.rfind(key, 0) == 0) pids.push_back(std::atoi(text.c_str() + strlen(key)));
      }
    }
    return pids;
  }
  // Exit status of the launcher process, or -1 when it did not end in time.
  int wait() {
    const auto until = Clock::now() + kDeadline;
    while (Clock::now() < until) {
      int status = 0;
      if (waitpid(pid, &status, WNOHANG) == pid) {
        pid = -1;
        return status;
      }
      std::this_thread::sleep_for(10ms);
    }
    return -1;
  }
};

std::string twoNodes(const std::string& marker, bool grandchild) {
  return "nodes:\n"
         "  - {executable: launch_test_child, name: one, args: ['" +
         marker + "']" + (grandchild ? ", env: {CHILD_GRANDCHILD: 1}" : "") +
         "}\n"
         "  - {executable: launch_test_child, name: two, args: ['" +
         marker + "']}\n";
}

}  // namespace

TEST(Launcher, SigtermToLauncherProcessLeavesNoChild) {
  const std::string marker = uniqueMarker();
  Leftovers leftovers{marker};
  ForkedLauncher fl(twoNodes(marker, true), true);
  ASSERT_TRUE(fl.waitForText("one|ready")) << fl.log();
  ASSERT_TRUE(fl.waitForText("two|ready")) << fl.log();
  leftovers.guard = guardPid(fl.log());
  EXPECT_GT(leftovers.guard, 0) << fl.log();
  const auto pids = fl.printedPids();
  ASSERT_EQ(pids.size(), 3u) << fl.log();
  ASSERT_EQ(kill(fl.pid, SIGTERM), 0);
  const int status = fl.wait();
  ASSERT_TRUE(WIFEXITED(status)) << status << "\n" << fl.log();
  EXPECT_EQ(WEXITSTATUS(status), 0) << fl.log();
  EXPECT_NE(fl.log().find("launch|received SIGTERM, stopping"), std::string::npos) << fl.log();
  EXPECT_TRUE(waitAllDead(pids));
  EXPECT_TRUE(waitAllDead(processesWithMarker(marker)));
  if (leftovers.guard > 0) {
    EXPECT_TRUE(waitAllDead({leftovers.guard})) << "the guard survived";
  }
}

TEST(Launcher, SigkilledLauncherLeavesNoOrphan) {
  const std::string marker = uniqueMarker();
  Leftovers leftovers{marker};
  ForkedLauncher fl(twoNodes(marker, false), false);
  ASSERT_TRUE(fl.waitForText("one|ready")) << fl.log();
  ASSERT_TRUE(fl.waitForText("two|ready")) << fl.log();
  const auto pids = fl.printedPids();
  ASSERT_EQ(pids.size(), 2u) << fl.log();
  ASSERT_EQ(kill(fl.pid, SIGKILL), 0);
  const int status = fl.wait();
  EXPECT_TRUE(WIFSIGNALED(status));
  EXPECT_TRUE(waitAllDead(pids)) << "PR_SET_PDEATHSIG did not kill the nodes";
  EXPECT_TRUE(waitAllDead(processesWithMarker(marker)));
}

// Issue 10, case 4: what a node forks, and a node that ignores SIGTERM, outlived a SIGKILLed
// launcher. The guard stops their groups: SIGTERM first, SIGKILL after the grace period.
TEST(Launcher, SigkilledLauncherLeavesNeitherNodesNorWhatTheyForked) {
  const std::string marker = uniqueMarker();
  Leftovers leftovers{marker};
  char dir_template[] = "/tmp/launch_test_XXXXXX";
  ASSERT_NE(mkdtemp(dir_template), nullptr);
  const std::string term_file = std::string(dir_template) + "/one-got-sigterm";
  ForkedLauncher fl(
      "nodes:\n"
      "  - {executable: launch_test_child, name: one, args: ['" +
          marker + "'], env: {CHILD_GRANDCHILD: 1, CHILD_TERM_FILE: " + term_file +
          "}}\n"
          "  - {executable: launch_test_child, name: two, args: ['" +
          marker +
          "'], env: {CHILD_IGNORE_TERM: 1}}\n"
          "grace_period_s: 0.5\n",
      false);
  ASSERT_TRUE(fl.waitForText("one|ready")) << fl.log();
  ASSERT_TRUE(fl.waitForText("two|ready")) << fl.log();
  leftovers.guard = guardPid(fl.log());
  EXPECT_GT(leftovers.guard, 0) << fl.log();
  const auto pids = fl.printedPids();  // one, its child (ignores SIGTERM), two
  ASSERT_EQ(pids.size(), 3u) << fl.log();
  ASSERT_EQ(kill(fl.pid, SIGKILL), 0);
  EXPECT_TRUE(WIFSIGNALED(fl.wait()));
  // Acceptance bound: 0.5 s of grace, then SIGKILL.
  EXPECT_TRUE(waitAllDead(pids, 5s)) << alivePids(pids);
  const auto strays = processesWithMarker(marker);
  EXPECT_TRUE(strays.empty()) << alivePids(strays);
  if (leftovers.guard > 0) {
    EXPECT_TRUE(waitAllDead({leftovers.guard}, 5s)) << "the guard survived";
  }
  // A node is stopped, not just killed: it can still bring its hardware to a safe state.
  EXPECT_EQ(access(term_file.c_str(), F_OK), 0) << "node 'one' got no SIGTERM";
  unlink(term_file.c_str());
  rmdir(dir_template);
}

// Neither a node nor the guard holds descriptors besides its own, even when the embedding process
// opened one without O_CLOEXEC: a pipe held by a stray process would keep its reader waiting.
TEST(Launcher, NodesAndGuardInheritNoDescriptors) {
  const int stray = open("/dev/null", O_RDONLY);  // NOLINT(android-cloexec-open): on purpose
  ASSERT_GE(stray, 0);
  Collector c;
  al::Launcher launcher(
      describe("nodes:\n  - {executable: launch_test_child, name: f, env: {CHILD_PRINT_FDS: 1}}\n"),
      collectTo(c));
  Running running(launcher);
  ASSERT_TRUE(c.waitFor([&] { return c.has("f", "ready"); })) << c.dump();
  const auto fds = c.matching("f", "fds=");
  ASSERT_EQ(fds.size(), 1u) << c.dump();
  EXPECT_EQ(fds[0].text, "fds=0 1 2");
  const pid_t guard = guardPid(c.dump());
  ASSERT_GT(guard, 0) << c.dump();
  EXPECT_EQ(processName(guard), "launch-guard");
  std::vector<std::string> guard_fds;
  if (DIR* dir = opendir(("/proc/" + std::to_string(guard) + "/fd").c_str())) {
    while (dirent* e = readdir(dir)) {
      if (e->d_name[0] == '.') continue;
      char target[256] = {};
      const std::string link = "/proc/" + std::to_string(guard) + "/fd/" + e->d_name;
      const ssize_t n = readlink(link.c_str(), target, sizeof(target) - 1);
      guard_fds.push_back(std::string(e->d_name) + "=" +
                          (n > 0 ? std::string(target, static_cast<std::size_t>(n)) : "?"));
    }
    closedir(dir);
  }
  std::sort(guard_fds.begin(), guard_fds.end());
  ASSERT_EQ(guard_fds.size(), 4u);  // /dev/null as 0, 1, 2 and its socket to the launcher
  EXPECT_EQ(guard_fds[0], "0=/dev/null");
  EXPECT_EQ(guard_fds[1], "1=/dev/null");
  EXPECT_EQ(guard_fds[2], "2=/dev/null");
  EXPECT_EQ(guard_fds[3].rfind("3=socket:", 0), 0u) << guard_fds[3];
  EXPECT_EQ(running.finish(), 0);
  // run() returns once the guard has let go of its socket: it is gone, or about to be reaped.
  EXPECT_TRUE(waitAllDead({guard}));
  close(stray);
}

// Without its guard the launcher could no longer promise that nothing outlives it: it stops.
TEST(Launcher, LosingTheGuardStopsTheLaunch) {
  Collector c;
  al::Launcher launcher(describe("nodes:\n  - {executable: launch_test_child, name: g}\n"),
                        collectTo(c));
  Running running(launcher);
  ASSERT_TRUE(c.waitFor([&] { return c.has("g", "ready"); })) << c.dump();
  const pid_t guard = guardPid(c.dump());
  ASSERT_GT(guard, 0) << c.dump();
  ASSERT_EQ(processName(guard), "launch-guard");
  ASSERT_EQ(kill(guard, SIGKILL), 0);
  EXPECT_EQ(running.finish(false), 1) << c.dump();
  EXPECT_TRUE(c.has("launch", "guard process (pid " + std::to_string(guard) + ") ended, stopping"))
      << c.dump();
  EXPECT_TRUE(c.has("g", "got SIGTERM")) << c.dump();
}
