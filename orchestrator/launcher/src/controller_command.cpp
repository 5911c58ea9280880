#include "shoal/launcher/controller_command.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <stdexcept>
#include <thread>
#include <vector>

#include "shoal/runtime/node_main.hpp"

extern char** environ;

namespace shoal::launcher {
std::string ChannelUrl(const runtime::BusConfig& b, const std::string& channel) {
  if (b.single_url()) return b.url;
  return "udpm://" + b.group + ":" + std::to_string(b.base_port + runtime::PortOffsetFor(channel)) +
         "?ttl=" + std::to_string(b.ttl);
}

std::string ShellQuote(const std::string& word) {
  if (!word.empty() && word.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_./:=,+@%-") ==
                           std::string::npos) {
    return word;
  }
  std::string q = "'";
  for (char c : word) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::map<std::string, std::string> ControllerPlaceholders(const ControllerCommandContext& c) {
  std::map<std::string, std::string> p;
  p["vehicle"] = ShellQuote(c.vehicle);
  p["run_id"] = ShellQuote(c.run_id);
  p["scenario"] = ShellQuote(c.scenario);
  p["state_channel"] = ShellQuote(c.vehicle + ".STATE");
  p["command_channel"] = ShellQuote(c.vehicle + ".COMMAND");
  std::string flags;
  for (const auto& w : runtime::BusFlagArgs(c.bus)) flags += (flags.empty() ? "" : " ") + ShellQuote(w);
  p["bus_flags"] = flags;
  p["lcm_group"] = ShellQuote(c.bus.group);
  p["lcm_port"] = std::to_string(c.bus.base_port);
  p["lcm_ttl"] = std::to_string(c.bus.ttl);
  if (c.lcm_url.empty()) {
    runtime::BusConfig ports = c.bus;
    ports.url.clear();
    p["state_url"] = ShellQuote(ChannelUrl(ports, c.vehicle + ".STATE"));
    p["command_url"] = ShellQuote(ChannelUrl(ports, c.vehicle + ".COMMAND"));
    p["control_url"] = ShellQuote(ChannelUrl(ports, "SHOAL_RUN_END"));
  } else {
    p["lcm_url"] = p["state_url"] = p["command_url"] = p["control_url"] = ShellQuote(c.lcm_url);
  }
  return p;
}

std::string ExpandTemplate(const std::string& t, const std::map<std::string, std::string>& values,
                           const std::string& what, const std::map<std::string, std::string>& hints) {
  std::string out;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t.compare(i, 2, "{{") == 0 || t.compare(i, 2, "}}") == 0) {
      out += t[i++];
      continue;
    }
    if (t[i] == '}') throw std::invalid_argument(what + ": unmatched '}' at character " + std::to_string(i + 1));
    if (t[i] != '{') {
      out += t[i];
      continue;
    }
    const auto end = t.find('}', i);
    if (end == std::string::npos) {
      throw std::invalid_argument(what + ": unmatched '{' at character " + std::to_string(i + 1));
    }
    const std::string name = t.substr(i + 1, end - i - 1);
    const auto it = values.find(name);
    if (it == values.end()) {
      std::string known;
      for (const auto& [k, v] : values) known += (known.empty() ? "{" : ", {") + k + "}";
      const auto hint = hints.find(name);
      throw std::invalid_argument(what + ": unknown placeholder {" + name + "}" +
                                  (hint == hints.end() ? "" : " (" + hint->second + ")") + "; known: " + known);
    }
    out += it->second;
    i = end;
  }
  return out;
}

std::string ExpandControllerCommand(const std::string& t, const ControllerCommandContext& c) {
  return ExpandTemplate(t, ControllerPlaceholders(c), "controller command",
                        {{"lcm_url", "only with --lcm-url: the port map has no single URL; use {state_url}, "
                                     "{command_url}, {control_url} or {bus_flags}"}});
}

ControllerProcess::ControllerProcess(const std::string& command, const std::string& log_path) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  posix_spawn_file_actions_addopen(&fa, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attr, 0);  // its own group: Stop() reaches whatever the shell starts
  std::vector<std::string> argv = {"/bin/sh", "-c", command};
  std::vector<char*> cargv;
  for (auto& a : argv) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  const int rc = posix_spawn(&pid_, "/bin/sh", &fa, &attr, cargv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&attr);
  if (rc != 0) throw std::runtime_error("cannot start /bin/sh for the controller: " + std::string(std::strerror(rc)));
}

ControllerProcess::~ControllerProcess() { Stop(std::chrono::milliseconds(0)); }

bool ControllerProcess::Exited() {
  if (exited_ || pid_ <= 0) return true;
  siginfo_t si{};
  if (::waitid(P_PID, static_cast<id_t>(pid_), &si, WEXITED | WNOHANG | WNOWAIT) != 0 || si.si_pid != pid_) return false;
  // The shell is a zombie, so its group id cannot be reused yet: end what it left behind, then reap it.
  ::kill(-pid_, SIGKILL);
  int st = 0;
  ::waitpid(pid_, &st, 0);
  exited_ = true;
  exit_code_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + (WIFSIGNALED(st) ? WTERMSIG(st) : 0);
  return true;
}

int ControllerProcess::Stop(std::chrono::milliseconds grace) {
  const auto wait = [this](std::chrono::milliseconds d) {
    const auto end = std::chrono::steady_clock::now() + d;
    while (!Exited() && std::chrono::steady_clock::now() < end) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    return Exited();
  };
  if (wait(grace)) return exit_code_;
  ::kill(-pid_, SIGTERM);
  if (wait(std::max(grace, std::chrono::milliseconds(500)))) return exit_code_;
  ::kill(-pid_, SIGKILL);
  int st = 0;
  ::waitpid(pid_, &st, 0);
  exited_ = true;
  exit_code_ = 128 + SIGKILL;
  return exit_code_;
}

}  // namespace shoal::launcher
