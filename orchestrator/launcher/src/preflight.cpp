#include "shoal/launcher/preflight.hpp"

#include <shoal/heartbeat_t.hpp>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>
#include <thread>

#include "shoal/launcher/children.hpp"
#include "shoal/launcher/placement.hpp"

namespace shoal::launcher {
namespace fs = std::filesystem;
using runtime::WallClock;

namespace {

constexpr const char* kChannel = "SHOAL_PROBE";
constexpr auto kPingEvery = std::chrono::milliseconds(50);

const char* kProbeUsage =
    "usage: shoal probe --run-id ID --name HOST [--timeout-s S] [--need EXE,...] [bus flags]\n"
    "The remote side of a run's preflight across hosts (docs/MULTIHOST.md): pings the\n"
    "launcher on SHOAL_PROBE every 50 ms and listens for its pings, until each side has\n"
    "heard the other (exit 0) or S seconds pass (default 3; exit 3, saying what it heard).\n"
    "  --need EXE,...  executables that must be next to this one (exit 3 naming a missing one)\n";

shoal::heartbeat_t Ping(const std::string& run_id, const std::string& sender, std::int64_t seq,
                        const std::string& note) {
  shoal::heartbeat_t h{};
  h.run_id = run_id;
  h.sender = sender;
  h.seq = seq;
  h.window = -1;
  h.waiting_on = note;
  return h;
}

std::string FailureText(const runtime::Bus& bus) {
  std::string out;
  for (const auto& f : bus.send_failure_causes()) {
    out += (out.empty() ? "" : "; ") + std::to_string(f.count) + " failed (" + std::strerror(f.error) + ")";
  }
  return out;
}

bool Contains(const std::string& csv, const std::string& item) {
  for (const auto& x : runtime::SplitList(csv)) {
    if (x == item) return true;
  }
  return false;
}

}  // namespace

int ProbeMain(int argc, char** argv) {
  return runtime::RunNodeMain("shoal probe", kProbeUsage, argc - 1, argv + 1, {"run-id", "name", "timeout-s", "need"},
                              [&](const runtime::Args& a) -> int {
    const std::string run_id = a.Get("run-id"), name = a.Get("name");
    if (run_id.empty() || name.empty()) throw std::invalid_argument("--run-id and --name are required");
    const double timeout_s = a.GetDouble("timeout-s", 3.0);
    // The folder it was started from (the host's bin dir), links not resolved.
    const std::string argv0 = argv[0];
    std::string dir = argv0.find('/') != std::string::npos ? fs::path(argv0).parent_path().string() : "";
    if (dir.empty()) {
      char self[4096];
      const ssize_t n = ::readlink("/proc/self/exe", self, sizeof self - 1);
      dir = n > 0 ? fs::path(std::string(self, static_cast<std::size_t>(n))).parent_path().string() : ".";
    }
    for (const auto& exe : runtime::SplitList(a.Get("need"))) {
      if (::access((dir + "/" + exe).c_str(), X_OK) != 0) {
        std::cerr << "shoal probe " << name << ": missing executable " << dir << "/" << exe << "\n";
        return 3;
      }
    }
    runtime::BusConfig config = runtime::BusConfigFromArgs(a);
    config.run_id = run_id;
    runtime::Bus bus(config);
    bool heard_launcher = false, launcher_heard_me = false;
    bus.Subscribe<shoal::heartbeat_t>(kChannel, [&](const shoal::heartbeat_t& h, const std::string&) {
      if (h.sender != "launcher") return;
      heard_launcher = true;
      launcher_heard_me = launcher_heard_me || Contains(h.waiting_on, name);
    });
    const auto end = WallClock::now() + std::chrono::milliseconds(static_cast<long long>(timeout_s * 1e3));
    std::int64_t seq = 0;
    int failed_in_a_row = 0, after_done = 0;
    while (WallClock::now() < end) {
      if (bus.Publish(kChannel, Ping(run_id, "probe:" + name, seq++, heard_launcher ? "heard" : ""))) {
        failed_in_a_row = 0;
      } else if (++failed_in_a_row >= 5) {
        break;  // every send fails: no route (ENETUNREACH) or a firewall (EPERM); no need to wait
      }
      if (heard_launcher && launcher_heard_me && ++after_done > 3) break;  // a few more "heard" pings
      const auto next = WallClock::now() + kPingEvery;
      while (WallClock::now() < next) bus.HandleUntil(next);
    }
    std::cerr << "shoal probe " << name << ": heard the launcher: " << (heard_launcher ? "yes" : "no")
              << "; the launcher heard this host: " << (launcher_heard_me ? "yes" : "no")
              << "; sends: " << (bus.send_failures() == 0 ? "all sent" : FailureText(bus)) << "\n";
    return heard_launcher && launcher_heard_me ? 0 : 3;
  });
}

std::string PreflightHosts(const runtime::Scenario& s, const RunContext& ctx, const std::vector<NodeSpec>& specs,
                           double timeout_s) {
  struct Host {
    std::string name;
    std::unique_ptr<ChildProcess> probe;
    bool heard{false};        // a ping from it
    bool heard_us{false};     // it says it heard ours
  };
  std::vector<Host> hosts;
  for (const auto& h : RemoteHosts(specs)) {
    std::string need;
    std::set<std::string> seen;
    for (const auto& n : specs) {
      if (n.host == h && seen.insert(n.argv.front()).second) need += (need.empty() ? "" : ",") + n.argv.front();
    }
    std::vector<std::string> argv = {BinDirFor(s, h, ctx.bin_dir) + "/shoal", "probe", "--run-id", ctx.run_id,
                                     "--name", h, "--timeout-s", std::to_string(timeout_s), "--need", need};
    for (const auto& w : runtime::BusFlagArgs(ctx.bus)) argv.push_back(w);
    Host host;
    host.name = h;
    host.probe = std::make_unique<ChildProcess>("probe-" + h, RemoteArgv(s, h, "probe", argv),
                                                ctx.out_dir + "/preflight-" + h + ".log");
    hosts.push_back(std::move(host));
  }
  if (hosts.empty()) return "";

  runtime::BusConfig config = ctx.bus;
  runtime::Bus bus(config);
  bus.Subscribe<shoal::heartbeat_t>(kChannel, [&](const shoal::heartbeat_t& p, const std::string&) {
    for (auto& h : hosts) {
      if (p.sender == "probe:" + h.name) {
        h.heard = true;
        h.heard_us = h.heard_us || p.waiting_on == "heard";
      }
    }
  });
  // The probes end by themselves within timeout_s of starting; the remote
  // shells get a few seconds more to connect (ssh) before they are stopped.
  const auto give_up = WallClock::now() + std::chrono::milliseconds(static_cast<long long>(timeout_s * 1e3) + 5000);
  std::int64_t seq = 0;
  for (;;) {
    std::string heard;
    bool running = false;
    for (auto& h : hosts) {
      if (h.heard) heard += (heard.empty() ? "" : ",") + h.name;
      running = !h.probe->Reap() || running;
    }
    if (!running || WallClock::now() > give_up) break;
    bus.Publish(kChannel, Ping(ctx.run_id, "launcher", seq++, heard));
    const auto next = WallClock::now() + kPingEvery;
    while (WallClock::now() < next) bus.HandleUntil(next);
  }
  for (auto& h : hosts) h.probe->Stop(200);

  std::string out;
  const std::string ports = std::to_string(ctx.bus.base_port) + "-" +
                            std::to_string(ctx.bus.base_port + 1 + runtime::kHashedPorts);
  for (auto& h : hosts) {
    if (h.heard && h.heard_us && h.probe->status() == 0) continue;
    const std::string log = h.probe->LogTail(50);  // the probe says a few lines at most
    std::string cause;
    const int code = WIFEXITED(h.probe->status()) ? WEXITSTATUS(h.probe->status()) : -1;
    const bool no_route = log.find("Network is unreachable") != std::string::npos ||
                          log.find("join the multicast group: No such device") != std::string::npos;
    if (log.find("missing executable") != std::string::npos) {
      cause = "a node executable is missing there (set hosts." + h.name + ".bin_dir to where Shoal is installed)";
    } else if (no_route) {
      cause = "it has no multicast route (" +
              std::string(log.find("No such device") != std::string::npos ? "it cannot join the group: 'No such device'"
                                                                           : "its sends fail: 'Network is unreachable'") +
              "): add one, e.g. ip route add 224.0.0.0/4 dev <its LAN interface>";
    } else if (!h.heard && log.find("heard the launcher") == std::string::npos) {
      cause = "the probe did not run there: the remote shell " + h.probe->DescribeExit() +
              (code == 127 || code == 126 ? " (command not found: is Shoal installed at " +
                                                BinDirFor(s, h.name, ctx.bin_dir) + " on " + h.name +
                                                "? hosts." + h.name + ".bin_dir says where)"
                                          : code == 255 ? " (ssh could not connect or log in?)" : "");
    } else if (log.find("Operation not permitted") != std::string::npos) {
      cause = "a firewall there refuses its multicast sends ('Operation not permitted'): allow UDP to " +
              ctx.bus.group + " ports " + ports;
    } else if (h.heard && !h.heard_us) {
      cause = "its multicast reaches this host but this host's does not reach it: a firewall there dropping UDP "
              "ports " + ports + ", or this host's multicast route on another interface than the LAN";
    } else if (!h.heard && log.find("heard the launcher: yes") != std::string::npos) {
      cause = "this host's multicast reaches it but its multicast does not reach this host: a firewall here "
              "dropping UDP ports " + ports + ", its multicast route on another interface, or a TTL too small "
              "for a router between (ttl " + std::to_string(ctx.bus.ttl) + ")";
    } else {
      cause = "no multicast either way: likely the TTL (ttl " + std::to_string(ctx.bus.ttl) +
              "; each multicast router on the way needs one more: orchestrator.lcm_ttl), IGMP snooping on a "
              "switch without a querier, a firewall dropping UDP ports " + ports + ", or the hosts' multicast "
              "routes on different networks";
    }
    out += "shoal: preflight: host " + h.name + ": " + cause + ".\n  " + fs::path(h.probe->log_path()).filename().string() +
           ":\n" + h.probe->LogTail(4);
  }
  return out;
}

}  // namespace shoal::launcher
