// Helper node for the launcher tests. Behaviour comes from environment variables so that argv is
// exactly what the launcher passed:
//   CHILD_EXIT_AFTER_MS=N   exit after N ms (code CHILD_EXIT_CODE, default 0)
//   CHILD_IGNORE_TERM=1     ignore SIGTERM
//   CHILD_GRANDCHILD=1      fork a helper that stays in the process group and sleeps
//   CHILD_PARTIAL=text      write text without a newline just before exiting by itself
//   CHILD_PRINT_ENV=VAR     print VAR's value
//   CHILD_PRINT_FDS=1       print the open descriptors, "fds=0 1 2"
//   CHILD_TERM_FILE=path    create path when SIGTERM ends it (stdout may be gone by then)
#include <dirent.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

namespace {

volatile sig_atomic_t g_term = 0;
void onTerm(int) {
  g_term = 1;
}

int envInt(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v ? std::atoi(v) : fallback;
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  std::printf("started pid=%d\n", static_cast<int>(getpid()));
  for (int i = 0; i < argc; ++i)
    std::printf("argv[%d]=%s\n", i, argv[i]);
  if (const char* var = std::getenv("CHILD_PRINT_ENV")) {
    const char* value = std::getenv(var);
    std::printf("env %s=%s\n", var, value ? value : "(unset)");
  }
  std::fprintf(stderr, "to-stderr pid=%d\n", static_cast<int>(getpid()));
  if (envInt("CHILD_PRINT_FDS", 0) != 0) {
    std::vector<int> open_fds;
    if (DIR* dir = opendir("/proc/self/fd")) {
      while (dirent* e = readdir(dir)) {
        if (e->d_name[0] != '.' && std::atoi(e->d_name) != dirfd(dir)) {
          open_fds.push_back(std::atoi(e->d_name));
        }
      }
      closedir(dir);
    }
    std::sort(open_fds.begin(), open_fds.end());
    std::string fds;
    for (int fd : open_fds)
      fds += (fds.empty() ? "" : " ") + std::to_string(fd);
    std::printf("fds=%s\n", fds.c_str());
  }

  if (envInt("CHILD_IGNORE_TERM", 0) != 0) {
    signal(SIGTERM, SIG_IGN);
  } else {
    signal(SIGTERM, onTerm);
  }
  if (envInt("CHILD_GRANDCHILD", 0) != 0) {
    const pid_t helper = fork();
    if (helper == 0) {
      signal(SIGTERM, SIG_IGN);  // only the group SIGKILL gets rid of it
      for (;;)
        pause();
    }
    std::printf("grandchild=%d\n", static_cast<int>(helper));
  }
  std::printf("ready\n");

  const int exit_after_ms = envInt("CHILD_EXIT_AFTER_MS", -1);
  const auto start = std::chrono::steady_clock::now();
  while (g_term == 0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (exit_after_ms >= 0 &&
        std::chrono::steady_clock::now() - start >= std::chrono::milliseconds(exit_after_ms)) {
      if (const char* partial = std::getenv("CHILD_PARTIAL")) {
        std::fputs(partial, stdout);
        std::fflush(stdout);
      }
      return envInt("CHILD_EXIT_CODE", 0);
    }
  }
  if (const char* path = std::getenv("CHILD_TERM_FILE")) {
    if (FILE* f = std::fopen(path, "w")) std::fclose(f);
  }
  std::printf("got SIGTERM\n");
  return 0;
}
