#include <amr/launch/launcher.hpp>

#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <sys/eventfd.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/signalfd.h>
#include <sys/socket.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>

extern char** environ;

namespace amr::launch {
namespace {

// A supervisor is inherently about wall-clock deadlines (grace period, back-off), so unlike the
// algorithm libraries it reads the steady clock itself.
using Clock = std::chrono::steady_clock;

constexpr std::size_t kReadChunk = 65536;
constexpr std::size_t kMaxLineBytes = 65536;     // longer lines are split, not buffered forever
constexpr std::size_t kMaxDrainBytes = 1 << 20;  // per drain, so a chatty grandchild can't stall us
constexpr int kFallbackPollMs = 50;              // child polling when pidfd_open is unavailable

std::string errnoText(int err) {
  return std::strerror(err);
}

std::string signalName(int sig) {
  const char* abbrev = sigabbrev_np(sig);
  return abbrev ? std::string("SIG") + abbrev : std::to_string(sig);
}

std::string seconds(double s) {
  std::ostringstream o;
  o << std::setprecision(3) << s << " s";
  return o.str();
}

void closeFd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

// Closes every descriptor from `first` on; close_range() where the kernel has it.
void closeFrom(int first) {
#ifdef SYS_close_range
  if (::syscall(SYS_close_range, static_cast<unsigned>(first), ~0U, 0U) == 0) return;
#endif
  rlimit lim{};
  const rlim_t top =
      ::getrlimit(RLIMIT_NOFILE, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY ? lim.rlim_cur : 65536;
  for (rlim_t fd = static_cast<rlim_t>(first); fd < top; ++fd)
    ::close(static_cast<int>(fd));
}

// Marks every descriptor from `first` on close-on-exec. Async-signal-safe (runs after fork).
void markCloexecFrom(int first) {
#ifdef SYS_close_range
  if (::syscall(SYS_close_range, static_cast<unsigned>(first), ~0U, 4U /* CLOSE_RANGE_CLOEXEC */) ==
      0) {
    return;
  }
#endif
  rlimit lim{};
  const rlim_t top =
      ::getrlimit(RLIMIT_NOFILE, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY ? lim.rlim_cur : 65536;
  for (rlim_t fd = static_cast<rlim_t>(first); fd < top; ++fd) {
    const int flags = ::fcntl(static_cast<int>(fd), F_GETFD);
    if (flags >= 0 && (flags & FD_CLOEXEC) == 0) {
      ::fcntl(static_cast<int>(fd), F_SETFD, flags | FD_CLOEXEC);
    }
  }
}

// One message to the guard: node `slot` now runs in process group `pgid` (0: none any more).
struct GuardMessage {
  std::int32_t slot = 0;
  std::int32_t pgid = 0;
};

double monotonicSeconds() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

// The guard process: a forked copy of the launcher that outlives it. It records each node's
// process group; when its socket reads EOF, the launcher has ended (any way, SIGKILL included)
// and every group still recorded gets SIGTERM, then SIGKILL after the grace period. A normal
// launcher clears each group once it has reaped the node, so then the guard just exits.
// Runs after fork() in a possibly multi-threaded process: async-signal-safe calls only, and no
// allocation (`slots` is this process's copy of a buffer sized before fork()).
[[noreturn]] void runGuard(int sock, int devnull, pid_t* slots, std::size_t slot_count,
                           double grace_s) {
  // Own group: Ctrl-C, or a signal to the launcher's group, must not take the guard along.
  ::setpgid(0, 0);
  ::prctl(PR_SET_NAME, "launch-guard");
  [[maybe_unused]] const int cwd_rc = ::chdir("/");  // holds no directory busy
  struct sigaction act {};
  act.sa_handler = SIG_DFL;
  for (int sig = 1; sig < NSIG; ++sig)
    ::sigaction(sig, &act, nullptr);
  // SIGTERM too: systemd signals the whole cgroup on stop, and the guard must stay until the
  // launcher has stopped the nodes (it acts on the socket's EOF only; SIGKILL still ends it).
  act.sa_handler = SIG_IGN;
  for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE})
    ::sigaction(sig, &act, nullptr);
  sigset_t none;
  sigemptyset(&none);
  ::sigprocmask(SIG_SETMASK, &none, nullptr);
  // Nothing of the launcher's may stay open here (a node's output pipe would never see EOF):
  // /dev/null as 0-2, the socket as 3.
  const int high = ::fcntl(sock, F_DUPFD, 10);
  for (int fd = 0; fd < 3; ++fd)
    ::dup2(devnull, fd);
  if (high < 0 || ::dup2(high, 3) != 3) ::_exit(1);
  closeFrom(4);
  const pid_t self = ::getpid();
  if (::send(3, &self, sizeof(self), MSG_NOSIGNAL) != sizeof(self)) ::_exit(1);
  for (;;) {
    GuardMessage m;
    const ssize_t n = ::recv(3, &m, sizeof(m), 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // EOF: the launcher is gone or done
    if (n == sizeof(m) && m.slot >= 0 && static_cast<std::size_t>(m.slot) < slot_count) {
      slots[m.slot] = m.pgid;
    }
  }
  // Drops groups that are empty, so that their ids, once free, are never signalled again.
  auto signalGroups = [&](int sig) {
    bool any = false;
    for (std::size_t i = 0; i < slot_count; ++i) {
      if (slots[i] <= 0) continue;
      if (::kill(-slots[i], sig) != 0 && errno == ESRCH) {
        slots[i] = 0;
      } else {
        any = true;
      }
    }
    return any;
  };
  if (signalGroups(SIGTERM)) {
    constexpr int kCheckMs = 50;  // only during the grace period after the launcher died
    const double deadline = monotonicSeconds() + grace_s;
    for (;;) {
      const double left_s = deadline - monotonicSeconds();
      if (left_s <= 0) break;
      const double left_ms = left_s * 1000.0;
      ::poll(nullptr, 0, left_ms < kCheckMs ? static_cast<int>(left_ms) + 1 : kCheckMs);
      if (!signalGroups(0)) break;
    }
    signalGroups(SIGKILL);
  }
  ::_exit(0);
}

bool isExecutableFile(const std::filesystem::path& p) {
  std::error_code ec;
  return std::filesystem::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
}

// Child side of spawn(): only async-signal-safe calls, everything is prepared before fork().
[[noreturn]] void execChild(const char* path, char* const* argv, char* const* envp,
                            pid_t parent_pid, int devnull, int out_fd, int err_fd, int report_fd,
                            int guard_fd, std::size_t slot) {
  int stage = 0;
  auto fail = [&](int which) {
    const int report[2] = {which, errno};
    [[maybe_unused]] ssize_t n = ::write(report_fd, report, sizeof(report));
    ::_exit(kExitStartFailure);
  };
  // Own process group so the launcher can signal a node together with its helpers.
  if (::setpgid(0, 0) != 0) fail(stage);
  ++stage;
  // SIGTERM, not SIGKILL, so that a node can still stop its hardware; the guard escalates.
  if (::prctl(PR_SET_PDEATHSIG, SIGTERM) != 0) fail(stage);
  // The launcher may have died between fork() and prctl(): then nobody would stop us.
  if (::getppid() != parent_pid) ::_exit(kExitStartFailure);
  ++stage;
  // Registered before any code of the node runs. Race-free: while this process holds the
  // launcher's end of the socket (until execve), the guard cannot have read EOF yet.
  if (guard_fd >= 0) {
    const GuardMessage m{static_cast<std::int32_t>(slot), static_cast<std::int32_t>(::getpid())};
    if (::send(guard_fd, &m, sizeof(m), MSG_NOSIGNAL) != sizeof(m)) fail(stage);
  }
  ++stage;
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  for (int sig = 1; sig < NSIG; ++sig)
    ::sigaction(sig, &dfl, nullptr);
  sigset_t none;
  sigemptyset(&none);
  if (::sigprocmask(SIG_SETMASK, &none, nullptr) != 0) fail(stage);
  ++stage;
  const int from[3] = {devnull, out_fd, err_fd};
  for (int target = 0; target < 3; ++target) {
    if (from[target] == target) {
      if (::fcntl(target, F_SETFD, 0) != 0) fail(stage);
    } else if (::dup2(from[target], target) < 0) {
      fail(stage);
    }
  }
  ++stage;
  // Descriptors the embedding process opened without O_CLOEXEC must not leak into nodes.
  // CLOSE_RANGE_CLOEXEC needs Linux 5.11; the Jetsons' L4T 5.10 kernel gets the fcntl loop.
  // (They are closed on exec, not now: the guard's socket must stay open until then.)
  markCloexecFrom(3);
  ::execve(path, argv, envp);
  fail(stage);
  ::_exit(kExitStartFailure);  // not reached
}

const char* kStageNames[] = {"setpgid",
                             "prctl(PR_SET_PDEATHSIG)",
                             "registering with the launch guard",
                             "sigprocmask",
                             "dup2",
                             "execve"};
constexpr int kLastStage = 5;

}  // namespace

std::vector<std::string> LauncherOptions::validate() const {
  std::vector<std::string> errors;
  if (grace_period_s && (!std::isfinite(*grace_period_s) || *grace_period_s < 0)) {
    errors.push_back("grace_period_s must be a finite number >= 0");
  }
  if (!std::isfinite(respawn_max_delay_s) || respawn_max_delay_s <= 0) {
    errors.push_back("respawn_max_delay_s must be > 0");
  }
  if (!std::isfinite(respawn_reset_after_s) || respawn_reset_after_s < 0) {
    errors.push_back("respawn_reset_after_s must be >= 0");
  }
  return errors;
}

struct Launcher::Impl {
  struct Channel {
    int fd = -1;
    std::size_t node = 0;
    OutputLine::Source source = OutputLine::Source::kStdout;
    std::string buffer;
  };
  struct NodeState {
    std::string path;   // resolved executable
    std::string label;  // output prefix
    pid_t pid = -1;
    int pidfd = -1;
    Clock::time_point started{};
    double next_delay_s = 1.0;
    std::optional<Clock::time_point> respawn_at;
  };
  enum class Phase { kRunning, kStopping };

  Launcher& self;
  std::vector<NodeState> nodes;
  std::vector<Channel> channels;
  int stop_fd = -1;
  int signal_fd = -1;
  std::atomic<bool> stop_requested{false};
  bool ran = false;
  bool poll_children = false;  // pidfd_open unsupported
  Phase phase = Phase::kRunning;
  int exit_code = 0;
  double grace_s = 5.0;
  std::optional<Clock::time_point> kill_deadline;
  bool killed = false;
  int guard_fd = -1;  // launcher's end of the socket to the guard; CLOEXEC, nodes never keep it
  pid_t guard_pid = -1;
  std::vector<pid_t> guard_slots;  // preallocated for the guard, one per node

  explicit Impl(Launcher& l) : self(l) {}

  ~Impl() {
    closeFd(stop_fd);
    closeFd(signal_fd);
    closeFd(guard_fd);
  }

  void emit(const std::string& label, OutputLine::Source source, std::string_view text) {
    const auto& opt = self.options_;
    if (opt.line_sink) {
      opt.line_sink(OutputLine{label, source, text});
      return;
    }
    std::ostream& os = source == OutputLine::Source::kStderr ? (opt.err ? *opt.err : std::cerr)
                                                             : (opt.out ? *opt.out : std::cout);
    os << '[' << label << "] " << text << '\n';
    os.flush();
  }
  void log(const std::string& text) { emit("launch", OutputLine::Source::kLaunch, text); }

  const NodeDescription& desc(std::size_t i) const { return self.description_.nodes[i]; }
  std::size_t liveCount() const {
    return static_cast<std::size_t>(
        std::count_if(nodes.begin(), nodes.end(), [](const NodeState& n) { return n.pid > 0; }));
  }
  bool respawnPending() const {
    return std::any_of(nodes.begin(), nodes.end(),
                       [](const NodeState& n) { return n.respawn_at.has_value(); });
  }

  // Forks the guard through an intermediate process that exits at once: the guard is then
  // nobody's child here (it is adopted by init), so it never shows among the nodes.
  void startGuard() {
    int sv[2] = {-1, -1};
    if (::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, sv) != 0) {
      throw LaunchError("socketpair: " + errnoText(errno));
    }
    int devnull = ::open("/dev/null", O_RDWR | O_CLOEXEC);
    if (devnull < 0) {
      const int err = errno;
      closeFd(sv[0]);
      closeFd(sv[1]);
      throw LaunchError("/dev/null: " + errnoText(err));
    }
    guard_slots.assign(nodes.size(), 0);
    const pid_t middle = ::fork();
    if (middle == 0) {
      ::close(sv[0]);  // the guard must see EOF when the launcher's end closes
      const pid_t guard = ::fork();
      if (guard == 0) runGuard(sv[1], devnull, guard_slots.data(), guard_slots.size(), grace_s);
      ::_exit(guard < 0 ? 1 : 0);
    }
    const int fork_err = errno;
    closeFd(sv[1]);
    closeFd(devnull);
    if (middle < 0) {
      closeFd(sv[0]);
      throw LaunchError("fork of the launch guard failed: " + errnoText(fork_err));
    }
    int status = 0;
    while (::waitpid(middle, &status, 0) < 0 && errno == EINTR) {
    }
    pid_t pid = -1;
    ssize_t n = 0;
    do {
      n = ::recv(sv[0], &pid, sizeof(pid), 0);
    } while (n < 0 && errno == EINTR);
    if (n != sizeof(pid)) {
      closeFd(sv[0]);
      throw LaunchError("the launch guard did not start");
    }
    guard_fd = sv[0];
    guard_pid = pid;
    log("guard process started (pid " + std::to_string(pid) +
        "): it stops the nodes if this launcher dies");
  }

  void tellGuard(std::size_t slot, pid_t pgid) {
    if (guard_fd < 0) return;
    const GuardMessage m{static_cast<std::int32_t>(slot), static_cast<std::int32_t>(pgid)};
    ssize_t n = 0;
    do {
      n = ::send(guard_fd, &m, sizeof(m), MSG_NOSIGNAL);
    } while (n < 0 && errno == EINTR);
    // A lost guard is noticed by the poll loop.
  }

  // The guard ended although this launcher lives: the promise that nothing outlives the
  // launcher cannot be kept any more, so the launch ends.
  void onGuardLost() {
    closeFd(guard_fd);
    if (phase == Phase::kStopping) return;
    log("guard process (pid " + std::to_string(guard_pid) + ") ended, stopping");
    if (exit_code == 0) exit_code = 1;
    beginStop();
  }

  // Every node is reaped and cleared by now: EOF makes the guard exit at once. Waits for that,
  // so that run() leaves no process behind.
  void stopGuard() {
    if (guard_fd < 0) return;
    ::shutdown(guard_fd, SHUT_WR);
    const auto until = Clock::now() + std::chrono::seconds(5);  // it has nothing left to stop
    bool gone = false;
    while (!gone) {
      const auto left = std::chrono::ceil<std::chrono::milliseconds>(until - Clock::now()).count();
      if (left <= 0) break;
      pollfd p{guard_fd, POLLIN, 0};
      const int rc = ::poll(&p, 1, static_cast<int>(std::min<long long>(left, 60'000)));
      if (rc < 0 && errno != EINTR) break;
      if (rc <= 0) continue;
      char buf[16];
      const ssize_t n = ::recv(guard_fd, buf, sizeof(buf), MSG_DONTWAIT);
      gone = n == 0 || (n < 0 && errno != EINTR && errno != EAGAIN);
    }
    closeFd(guard_fd);
    if (!gone) {
      log("guard process (pid " + std::to_string(guard_pid) + ") did not exit");
      return;
    }
    // As PID 1 or a subreaper, the orphaned guard is ours to reap.
    int subreaper = 0;
    if (::getpid() == 1 || (::prctl(PR_GET_CHILD_SUBREAPER, &subreaper) == 0 && subreaper != 0)) {
      int status = 0;
      while (::waitpid(guard_pid, &status, 0) < 0 && errno == EINTR) {
      }
    }
  }

  // Returns "" on success, else why the node could not be started.
  std::string spawn(std::size_t i) {
    NodeState& st = nodes[i];
    const NodeDescription& d = desc(i);
    std::vector<std::string> args = nodeArguments(d);
    args.insert(args.begin(), st.path);
    std::vector<char*> argv;
    argv.reserve(args.size() + 1);
    for (auto& a : args)
      argv.push_back(a.data());
    argv.push_back(nullptr);

    std::vector<std::string> env_strings;
    for (char** e = environ; e && *e; ++e) {
      std::string_view entry(*e);
      const auto eq = entry.find('=');
      const std::string_view var = entry.substr(0, eq);
      const bool overridden =
          std::any_of(d.env.begin(), d.env.end(), [&](const auto& kv) { return kv.first == var; });
      if (!overridden) env_strings.emplace_back(entry);
    }
    for (const auto& [k, v] : d.env)
      env_strings.push_back(k + "=" + v);
    std::vector<char*> envp;
    envp.reserve(env_strings.size() + 1);
    for (auto& e : env_strings)
      envp.push_back(e.data());
    envp.push_back(nullptr);

    int out_pipe[2] = {-1, -1};
    int err_pipe[2] = {-1, -1};
    int report_pipe[2] = {-1, -1};
    int devnull = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
    auto cleanup = [&] {
      for (int* fd : {&out_pipe[0], &out_pipe[1], &err_pipe[0], &err_pipe[1], &report_pipe[0],
                      &report_pipe[1], &devnull}) {
        closeFd(*fd);
      }
    };
    if (devnull < 0 || ::pipe2(out_pipe, O_CLOEXEC) != 0 || ::pipe2(err_pipe, O_CLOEXEC) != 0 ||
        ::pipe2(report_pipe, O_CLOEXEC) != 0) {
      const int err = errno;
      cleanup();
      return "cannot create pipes: " + errnoText(err);
    }
    const pid_t parent = ::getpid();
    const pid_t pid = ::fork();
    if (pid < 0) {
      const int err = errno;
      cleanup();
      return "fork failed: " + errnoText(err);
    }
    if (pid == 0) {
      execChild(st.path.c_str(), argv.data(), envp.data(), parent, devnull, out_pipe[1],
                err_pipe[1], report_pipe[1], guard_fd, i);
    }
    // Also from the parent, so killpg() works whatever the child has got to.
    ::setpgid(pid, pid);
    closeFd(out_pipe[1]);
    closeFd(err_pipe[1]);
    closeFd(report_pipe[1]);
    closeFd(devnull);
    int report[2] = {0, 0};
    ssize_t n = 0;
    do {
      n = ::read(report_pipe[0], report, sizeof(report));
    } while (n < 0 && errno == EINTR);
    closeFd(report_pipe[0]);
    if (n > 0) {        // the child reported a failure before or in execve
      tellGuard(i, 0);  // before the reap: until then the zombie keeps the group id taken
      int status = 0;
      while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      }
      cleanup();
      const int stage = std::clamp(report[0], 0, kLastStage);
      return std::string(kStageNames[stage]) + " failed: " + errnoText(report[1]);
    }
    st.pid = pid;
    st.started = Clock::now();
    st.pidfd = static_cast<int>(::syscall(SYS_pidfd_open, pid, 0));
    if (st.pidfd < 0) poll_children = true;
    for (int fd : {out_pipe[0], err_pipe[0]}) {
      ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
    }
    channels.push_back(Channel{out_pipe[0], i, OutputLine::Source::kStdout, {}});
    channels.push_back(Channel{err_pipe[0], i, OutputLine::Source::kStderr, {}});
    log("started node '" + st.label + "' (pid " + std::to_string(pid) + ")");
    return {};
  }

  void emitLines(Channel& ch, bool flush_partial) {
    const std::string& label = nodes[ch.node].label;
    std::size_t start = 0;
    for (;;) {
      const std::size_t nl = ch.buffer.find('\n', start);
      if (nl == std::string::npos) break;
      emit(label, ch.source, std::string_view(ch.buffer).substr(start, nl - start));
      start = nl + 1;
    }
    ch.buffer.erase(0, start);
    while (ch.buffer.size() >= kMaxLineBytes) {
      emit(label, ch.source, std::string_view(ch.buffer).substr(0, kMaxLineBytes));
      ch.buffer.erase(0, kMaxLineBytes);
    }
    if (flush_partial && !ch.buffer.empty()) {
      emit(label, ch.source, ch.buffer);
      ch.buffer.clear();
    }
  }

  // Reads what is available; returns false once the channel is at EOF (or broken) and flushed.
  bool readChannel(Channel& ch, std::size_t max_bytes) {
    char buf[kReadChunk];
    std::size_t total = 0;
    while (total < max_bytes) {
      const ssize_t n = ::read(ch.fd, buf, sizeof(buf));
      if (n > 0) {
        ch.buffer.append(buf, static_cast<std::size_t>(n));
        total += static_cast<std::size_t>(n);
        emitLines(ch, false);
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return true;
      emitLines(ch, true);  // EOF or error
      return false;
    }
    return true;
  }

  void drainNode(std::size_t node) {
    for (auto& ch : channels) {
      if (ch.node == node && ch.fd >= 0 && !readChannel(ch, kMaxDrainBytes)) closeFd(ch.fd);
    }
    pruneChannels();
  }
  void pruneChannels() {
    channels.erase(
        std::remove_if(channels.begin(), channels.end(), [](const Channel& c) { return c.fd < 0; }),
        channels.end());
  }

  // True when the node's process has exited (it is then reaped and its group killed).
  bool tryReap(std::size_t i) {
    NodeState& st = nodes[i];
    siginfo_t info{};
    if (::waitid(P_PID, static_cast<id_t>(st.pid), &info, WEXITED | WNOHANG | WNOWAIT) != 0 ||
        info.si_pid != st.pid) {
      return false;
    }
    // The zombie still holds the group id, so this cannot hit an unrelated process group:
    // helpers a node leaves behind die with it.
    ::killpg(st.pid, SIGKILL);
    tellGuard(i, 0);
    int status = 0;
    while (::waitpid(st.pid, &status, 0) < 0 && errno == EINTR) {
    }
    const pid_t pid = st.pid;
    st.pid = -1;
    closeFd(st.pidfd);
    drainNode(i);
    onExit(i, pid, status);
    return true;
  }

  void onExit(std::size_t i, pid_t pid, int status) {
    NodeState& st = nodes[i];
    const NodeDescription& d = desc(i);
    int code = 0;
    std::string what;
    if (WIFSIGNALED(status)) {
      code = 128 + WTERMSIG(status);
      what = "killed by signal " + std::to_string(WTERMSIG(status)) + " (" +
             signalName(WTERMSIG(status)) + ")";
    } else {
      code = WEXITSTATUS(status);
      what = "exited with code " + std::to_string(code);
    }
    if (pid > 0) log("node '" + st.label + "' (pid " + std::to_string(pid) + ") " + what);
    if (phase == Phase::kStopping) return;
    if (d.required) {
      log("required node '" + st.label + "' ended, stopping the launch");
      exit_code = code;
      beginStop();
      return;
    }
    if (d.respawn) {
      const double ran_s = std::chrono::duration<double>(Clock::now() - st.started).count();
      if (ran_s >= self.options_.respawn_reset_after_s) st.next_delay_s = d.respawn_delay_s;
      const double delay = st.next_delay_s;
      st.next_delay_s = std::min(delay * 2.0, self.options_.respawn_max_delay_s);
      st.respawn_at = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                         std::chrono::duration<double>(delay));
      log("respawning node '" + st.label + "' in " + seconds(delay));
    }
  }

  void signalAll(int sig) {
    for (auto& st : nodes) {
      if (st.pid > 0) ::killpg(st.pid, sig);
    }
  }

  void beginStop() {
    if (phase == Phase::kStopping) return;
    phase = Phase::kStopping;
    for (auto& st : nodes)
      st.respawn_at.reset();
    const std::size_t live = liveCount();
    if (live == 0) return;
    log("stopping " + std::to_string(live) + " node(s): SIGTERM, SIGKILL after " +
        seconds(grace_s));
    signalAll(SIGTERM);
    kill_deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                       std::chrono::duration<double>(grace_s));
  }

  void killNow(const std::string& why) {
    if (killed) return;
    killed = true;
    kill_deadline.reset();
    for (auto& st : nodes) {
      if (st.pid > 0) log(why + ": sending SIGKILL to node '" + st.label + "'");
    }
    signalAll(SIGKILL);
  }

  void stopRequest(const std::string& why) {
    if (phase == Phase::kRunning) {
      log(why + ", stopping");
      beginStop();
    } else {
      killNow(why + " again");
    }
  }

  int timeoutMs(Clock::time_point now) const {
    std::optional<Clock::time_point> next = kill_deadline;
    for (const auto& st : nodes) {
      if (st.respawn_at && (!next || *st.respawn_at < *next)) next = st.respawn_at;
    }
    int ms = -1;
    if (next) {
      const auto left = std::chrono::ceil<std::chrono::milliseconds>(*next - now).count();
      ms = static_cast<int>(std::clamp<long long>(left, 0, 60'000));
    }
    if (poll_children && (ms < 0 || ms > kFallbackPollMs)) ms = kFallbackPollMs;
    return ms;
  }

  void loop() {
    for (std::size_t i = 0; i < nodes.size() && phase == Phase::kRunning; ++i) {
      const std::string err = spawn(i);
      if (!err.empty()) {
        log("failed to start node '" + nodes[i].label + "': " + err);
        exit_code = kExitStartFailure;
        beginStop();
      }
    }
    std::vector<pollfd> fds;
    std::vector<std::size_t> pid_index;  // fds[kFirstPidfd + k] -> node
    constexpr std::size_t kFirstPidfd = 3;
    for (;;) {
      if (liveCount() == 0) {
        if (phase == Phase::kStopping) break;
        if (!respawnPending()) {
          log("all nodes have ended");
          break;
        }
      }
      fds.clear();
      pid_index.clear();
      fds.push_back({stop_fd, POLLIN, 0});
      fds.push_back({signal_fd, POLLIN, 0});  // ignored by poll() when -1
      fds.push_back({guard_fd, POLLIN, 0});   // readable only when the guard has ended
      for (std::size_t i = 0; i < nodes.size(); ++i) {
        if (nodes[i].pidfd >= 0) {
          fds.push_back({nodes[i].pidfd, POLLIN, 0});
          pid_index.push_back(i);
        }
      }
      const std::size_t first_channel = fds.size();
      for (const auto& ch : channels)
        fds.push_back({ch.fd, POLLIN, 0});

      const int rc = ::poll(fds.data(), fds.size(), timeoutMs(Clock::now()));
      if (rc < 0 && errno != EINTR) throw std::runtime_error("poll: " + errnoText(errno));

      // Output first, so a node's last lines come before the message about its exit.
      if (rc > 0) {
        for (std::size_t k = 0; k < channels.size(); ++k) {
          if (fds[first_channel + k].revents != 0 && !readChannel(channels[k], kReadChunk)) {
            closeFd(channels[k].fd);
          }
        }
        pruneChannels();
      }
      if (rc > 0 && fds[0].revents & POLLIN) {
        uint64_t count = 0;
        if (::read(stop_fd, &count, sizeof(count)) == sizeof(count)) {
          for (uint64_t c = 0; c < count && c < 2; ++c)
            stopRequest("stop requested");
        }
      }
      if (rc > 0 && signal_fd >= 0 && fds[1].revents & POLLIN) {
        signalfd_siginfo si{};
        while (::read(signal_fd, &si, sizeof(si)) == sizeof(si)) {
          stopRequest("received " + signalName(static_cast<int>(si.ssi_signo)));
        }
      }
      if (rc > 0 && guard_fd >= 0 && fds[2].revents != 0) onGuardLost();
      if (rc > 0) {
        for (std::size_t k = 0; k < pid_index.size(); ++k) {
          if (fds[kFirstPidfd + k].revents != 0) tryReap(pid_index[k]);
        }
      }
      if (poll_children) {
        for (std::size_t i = 0; i < nodes.size(); ++i) {
          if (nodes[i].pid > 0 && nodes[i].pidfd < 0) tryReap(i);
        }
      }
      const auto now = Clock::now();
      if (kill_deadline && now >= *kill_deadline) killNow("grace period over");
      if (phase == Phase::kRunning) {
        for (std::size_t i = 0; i < nodes.size(); ++i) {
          if (nodes[i].respawn_at && now >= *nodes[i].respawn_at) {
            nodes[i].respawn_at.reset();
            const std::string err = spawn(i);
            if (!err.empty()) {
              // Counts as a crash, so the back-off applies (a binary being rebuilt, say).
              log("failed to respawn node '" + nodes[i].label + "': " + err);
              onExit(i, -1, kExitStartFailure << 8);
            }
          }
        }
      }
    }
    // Helpers outside the group may still hold a pipe: take what is there, never wait for EOF.
    for (auto& ch : channels) {
      readChannel(ch, kMaxDrainBytes);
      emitLines(ch, true);
      closeFd(ch.fd);
    }
    channels.clear();
  }

  // Last resort when the loop throws: nothing may outlive run().
  void killAndReapAll() {
    signalAll(SIGKILL);
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      NodeState& st = nodes[i];
      if (st.pid > 0) {
        tellGuard(i, 0);
        int status = 0;
        while (::waitpid(st.pid, &status, 0) < 0 && errno == EINTR) {
        }
        st.pid = -1;
      }
      closeFd(st.pidfd);
    }
    for (auto& ch : channels)
      closeFd(ch.fd);
    channels.clear();
  }
};

Launcher::Launcher(LaunchDescription description, LauncherOptions options)
    : description_(std::move(description)), options_(std::move(options)) {
  std::vector<std::string> errors = options_.validate();
  impl_ = std::make_unique<Impl>(*this);
  if (description_.nodes.empty()) errors.push_back(description_.source + ": no nodes to launch");
  std::map<std::string, int> name_count;
  for (const auto& d : description_.nodes)
    ++name_count[d.name];
  for (const auto& d : description_.nodes) {
    std::string where = description_.source;
    if (d.line > 0) where += ':' + std::to_string(d.line);
    where += ": node '";
    where += d.fullName();
    where += "': ";
    Impl::NodeState st;
    st.label = name_count[d.name] > 1 ? d.fullName().substr(1) : d.name;
    st.next_delay_s = d.respawn_delay_s;
    if (d.name.empty()) errors.push_back(where + "empty name");
    if (d.executable.empty()) {
      errors.push_back(where + "empty executable");
    } else if (d.executable.find('/') != std::string::npos) {
      std::error_code ec;
      const auto p = std::filesystem::absolute(d.executable, ec);
      st.path = (ec ? std::filesystem::path(d.executable) : p).lexically_normal().string();
      if (!isExecutableFile(st.path)) {
        errors.push_back(where + "executable '" + st.path +
                         "' does not exist or is not executable");
      }
    } else if (!options_.exec_dir.empty()) {
      st.path = (options_.exec_dir / d.executable).string();
      if (!isExecutableFile(st.path)) {
        errors.push_back(where + "executable '" + d.executable + "' not found in " +
                         options_.exec_dir.string());
      }
    } else {
      const char* path_env = std::getenv("PATH");
      std::string_view dirs = path_env ? path_env : "";
      while (st.path.empty() && !dirs.empty()) {
        const auto colon = dirs.find(':');
        const std::string dir(dirs.substr(0, colon));
        dirs = colon == std::string_view::npos ? std::string_view{} : dirs.substr(colon + 1);
        const auto candidate = std::filesystem::path(dir.empty() ? "." : dir) / d.executable;
        if (isExecutableFile(candidate)) st.path = candidate.string();
      }
      if (st.path.empty()) {
        errors.push_back(where + "executable '" + d.executable + "' not found in PATH");
      }
    }
    if (!d.params_file.empty()) {
      std::error_code ec;
      if (!std::filesystem::is_regular_file(d.params_file, ec)) {
        errors.push_back(where + "params file '" + d.params_file + "' not found");
      }
    }
    impl_->nodes.push_back(std::move(st));
  }
  if (!errors.empty()) throw LaunchError(errors);
  impl_->grace_s = options_.grace_period_s.value_or(description_.grace_period_s.value_or(5.0));
  impl_->stop_fd = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  if (impl_->stop_fd < 0) throw LaunchError("eventfd: " + errnoText(errno));
}

Launcher::~Launcher() = default;

void Launcher::requestStop() noexcept {
  impl_->stop_requested.store(true);
  const uint64_t one = 1;
  [[maybe_unused]] ssize_t n = ::write(impl_->stop_fd, &one, sizeof(one));
}

int Launcher::run() {
  Impl& im = *impl_;
  if (im.ran) throw std::logic_error("amr::launch::Launcher::run() called twice");
  im.ran = true;
  if (im.stop_requested.load()) return 0;

  sigset_t stop_signals;
  sigset_t old_mask;
  sigemptyset(&stop_signals);
  for (int sig : {SIGINT, SIGTERM, SIGHUP})
    sigaddset(&stop_signals, sig);
  if (options_.handle_signals) {
    if (int e = ::pthread_sigmask(SIG_BLOCK, &stop_signals, &old_mask); e != 0) {
      throw LaunchError("pthread_sigmask: " + errnoText(e));
    }
    im.signal_fd = ::signalfd(-1, &stop_signals, SFD_CLOEXEC | SFD_NONBLOCK);
    if (im.signal_fd < 0) {
      const int e = errno;
      ::pthread_sigmask(SIG_SETMASK, &old_mask, nullptr);
      throw LaunchError("signalfd: " + errnoText(e));
    }
  }
  auto restoreSignals = [&] {
    if (im.signal_fd < 0) return;
    // Swallow what arrived during shutdown: it was meant for the launch, not to kill the caller.
    signalfd_siginfo si{};
    while (::read(im.signal_fd, &si, sizeof(si)) == sizeof(si)) {
    }
    closeFd(im.signal_fd);
    ::pthread_sigmask(SIG_SETMASK, &old_mask, nullptr);
  };
  try {
    im.startGuard();
    im.loop();
  } catch (...) {
    im.killAndReapAll();
    im.stopGuard();
    restoreSignals();
    throw;
  }
  im.stopGuard();
  restoreSignals();
  return im.exit_code;
}

}  // namespace amr::launch
