#include "shoal/launcher/children.hpp"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <deque>
#include <fstream>
#include <stdexcept>
#include <thread>

namespace shoal::launcher {
namespace {

volatile std::sig_atomic_t g_caught = 0;
volatile std::sig_atomic_t g_count = 0;

void OnSignal(int sig) {
  if (g_caught == 0) g_caught = sig;
  g_count = g_count + 1;
}

}  // namespace

std::string SignalName(int sig) {
  switch (sig) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    case SIGHUP: return "SIGHUP";
    case SIGKILL: return "SIGKILL";
    case SIGSEGV: return "SIGSEGV";
    case SIGABRT: return "SIGABRT";
    case SIGBUS: return "SIGBUS";
    case SIGFPE: return "SIGFPE";
    case SIGPIPE: return "SIGPIPE";
    case SIGQUIT: return "SIGQUIT";
    default: return "signal " + std::to_string(sig);
  }
}

ChildProcess::ChildProcess(std::string name, const std::vector<std::string>& argv, std::string log_path)
    : name_(std::move(name)), log_path_(std::move(log_path)) {
  if (argv.empty()) throw std::runtime_error("cannot start " + name_ + ": empty command");
  // Everything the child needs is prepared before fork: after it, only
  // async-signal-safe calls until exec.
  std::vector<char*> cargv;
  for (const auto& a : argv) cargv.push_back(const_cast<char*>(a.c_str()));
  cargv.push_back(nullptr);
  const int log_fd = ::open(log_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log_fd < 0) throw std::runtime_error("cannot write " + log_path_ + ": " + std::strerror(errno));
  int err_pipe[2];
  if (::pipe2(err_pipe, O_CLOEXEC) != 0) {
    ::close(log_fd);
    throw std::runtime_error("cannot start " + name_ + ": pipe: " + std::strerror(errno));
  }
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int e = errno;
    ::close(log_fd);
    ::close(err_pipe[0]);
    ::close(err_pipe[1]);
    throw std::runtime_error("cannot start " + name_ + ": fork: " + std::strerror(e));
  }
  if (pid == 0) {
    ::setpgid(0, 0);                        // its own group: a terminal's Ctrl-C reaches only the launcher
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);     // dies with the launcher, whatever kills the launcher
    if (::getppid() != parent) ::_exit(127);  // the launcher died before prctl took effect
    const int null_fd = ::open("/dev/null", O_RDONLY);
    if (null_fd >= 0) ::dup2(null_fd, STDIN_FILENO);
    ::dup2(log_fd, STDOUT_FILENO);
    ::dup2(log_fd, STDERR_FILENO);
    struct sigaction dfl {};
    dfl.sa_handler = SIG_DFL;
    ::sigaction(SIGINT, &dfl, nullptr);
    ::sigaction(SIGTERM, &dfl, nullptr);
    ::sigaction(SIGHUP, &dfl, nullptr);
    ::execvp(cargv[0], cargv.data());
    const int e = errno;
    [[maybe_unused]] ssize_t w = ::write(err_pipe[1], &e, sizeof e);
    ::_exit(127);
  }
  ::close(log_fd);
  ::close(err_pipe[1]);
  int e = 0;
  const ssize_t n = ::read(err_pipe[0], &e, sizeof e);  // EOF at exec: it started
  ::close(err_pipe[0]);
  ::setpgid(pid, pid);  // also from here, so the group exists whoever runs first
  pid_ = pid;
  if (n == static_cast<ssize_t>(sizeof e)) {
    ::waitpid(pid, &status_, 0);
    exited_ = true;
    throw std::runtime_error("cannot start " + name_ + " (" + argv.front() + "): " + std::strerror(e));
  }
}

bool ChildProcess::Reap() {
  if (exited_ || pid_ <= 0) return exited_;
  int st = 0;
  const pid_t r = ::waitpid(pid_, &st, WNOHANG);
  if (r == pid_) {
    status_ = st;
    exited_ = true;
  } else if (r < 0 && errno == ECHILD) {
    exited_ = true;  // reaped elsewhere
  }
  return exited_;
}

void ChildProcess::Stop(int grace_ms) {
  if (Reap() || pid_ <= 0) return;
  // The whole group: a child started through a shell (a controller's
  // command) takes what it started with it.
  ::kill(-pid_, SIGTERM);
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(grace_ms);
  while (std::chrono::steady_clock::now() < end) {
    if (Reap()) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ::kill(-pid_, SIGKILL);
  ::waitpid(pid_, &status_, 0);
  exited_ = true;
}

std::string ChildProcess::DescribeExit() const {
  if (!exited_) return "is running";
  if (WIFSIGNALED(status_)) {
    const int sig = WTERMSIG(status_);
    return "was killed by signal " + std::to_string(sig) + " (" + SignalName(sig) + ")";
  }
  if (WIFEXITED(status_)) return "exited with status " + std::to_string(WEXITSTATUS(status_));
  return "stopped (status " + std::to_string(status_) + ")";
}

std::string ChildProcess::LogTail(int lines) const {
  std::ifstream in(log_path_);
  std::deque<std::string> tail;
  std::string line;
  while (std::getline(in, line)) {
    if (line.size() > 300) line = line.substr(0, 300) + " ...";
    tail.push_back(line);
    if (static_cast<int>(tail.size()) > lines) tail.pop_front();
  }
  std::string out;
  for (const auto& l : tail) out += "    " + l + "\n";
  return out;
}

SignalGuard::SignalGuard() {
  g_caught = 0;
  g_count = 0;
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: a blocking wait returns EINTR and the loop sees the flag
  ::sigaction(SIGINT, &sa, &old_int_);
  ::sigaction(SIGTERM, &sa, &old_term_);
  ::sigaction(SIGHUP, &sa, &old_hup_);
}

SignalGuard::~SignalGuard() {
  ::sigaction(SIGINT, &old_int_, nullptr);
  ::sigaction(SIGTERM, &old_term_, nullptr);
  ::sigaction(SIGHUP, &old_hup_, nullptr);
}

int SignalGuard::caught() { return g_caught; }
int SignalGuard::count() { return g_count; }

}  // namespace shoal::launcher
