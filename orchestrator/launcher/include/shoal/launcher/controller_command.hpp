#pragma once
// A controller Shoal starts from a command template (docs/REPLAY.md,
// "Controller command"; docs/CONTROLLER.md, "Starting a controller"):
// `shoal replay --controller CMD` uses it for a controller under test, and
// `shoal run` for a scenario's `controller: {command: ...}`.
//
// The template is run with /bin/sh -c after its placeholders are replaced:
//   {vehicle}      the vehicle the controller drives
//   {run_id}       the run id its STATEs carry
//   {scenario}     the scenario file (the controller may read its section)
//   {state_channel} {command_channel}   <vehicle>.STATE, <vehicle>.COMMAND
//   {bus_flags}    --lcm-group G --lcm-port P --lcm-ttl T (Shoal's own flags)
//   {lcm_group} {lcm_port} {lcm_ttl}   the same, one by one
//   {state_url}    the LCM URL that carries <vehicle>.STATE
//   {command_url}  the LCM URL that carries <vehicle>.COMMAND
//   {control_url}  the LCM URL that carries SHOAL_RUN_END / SHOAL_ABORT
//   {lcm_url}      the one URL of everything, when a single URL is used
//                  (an error otherwise: the port map has no single URL)
// `{{` and `}}` are literal braces. Values are quoted for the shell when
// they hold anything but [A-Za-z0-9_./:=,+@%-] ({bus_flags} word by word),
// so a path with spaces or a URL with '?' stays one word.
#include <sys/types.h>

#include <chrono>
#include <map>
#include <string>

#include "shoal/runtime/bus.hpp"

namespace shoal::launcher {

struct ControllerCommandContext {
  std::string vehicle;
  std::string run_id;
  std::string scenario;
  runtime::BusConfig bus;   // the per-channel port map (distributed)
  std::string lcm_url;      // one URL for every channel ("" = the port map)
};

// Placeholder name (without braces) -> shell-ready value.
std::map<std::string, std::string> ControllerPlaceholders(const ControllerCommandContext& c);

// Throws std::invalid_argument naming an unknown or unavailable placeholder,
// or an unmatched brace.
std::string ExpandControllerCommand(const std::string& command_template, const ControllerCommandContext& c);

// The udpm URL that carries `channel` (the bus's one URL in single-URL mode).
std::string ChannelUrl(const runtime::BusConfig& bus, const std::string& channel);

// Replaces every {name} of `t` by values[name] ({{ and }} are literal
// braces). Throws std::invalid_argument starting with `what` on an unknown
// placeholder (with hints[name] when given) or an unmatched brace.
std::string ExpandTemplate(const std::string& t, const std::map<std::string, std::string>& values,
                           const std::string& what, const std::map<std::string, std::string>& hints = {});

// Quotes a word for /bin/sh when it needs it.
std::string ShellQuote(const std::string& word);

// `/bin/sh -c command` in its own process group, stdin from /dev/null,
// stdout and stderr to log_path; stopped (the whole group) on destruction.
class ControllerProcess {
 public:
  ControllerProcess(const std::string& command, const std::string& log_path);  // throws std::runtime_error
  ~ControllerProcess();
  ControllerProcess(const ControllerProcess&) = delete;
  ControllerProcess& operator=(const ControllerProcess&) = delete;

  // True once the process has exited (then exit_code() is set).
  bool Exited();
  // Waits up to `grace` for it to exit by itself, then SIGTERM to its group,
  // then SIGKILL after another `grace`. Returns the exit code (128 + signal
  // when killed by one).
  int Stop(std::chrono::milliseconds grace);
  int exit_code() const { return exit_code_; }
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_{-1};
  bool exited_{false};
  int exit_code_{-1};
};

}  // namespace shoal::launcher
