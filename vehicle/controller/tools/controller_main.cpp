// shoal-controller: the reference controller of one vehicle as its own process.
#include <cstdio>
#include <iostream>

#include "shoal/controller/node.hpp"
#include "shoal/runtime/node_main.hpp"
#include "shoal/runtime/run_files.hpp"

namespace {
const char* kUsage =
    "usage: shoal-controller --scenario FILE --vehicle NAME [--run-id ID] [--quiet] [--orphan-s S]\n"
    "Answers <NAME>.STATE with <NAME>.COMMAND (same utime) running the mission in the\n"
    "vehicle's `controller:` section of the scenario. Prints mission events as\n"
    "\"t=<sim s> <vehicle> <event>\" lines. Exits on SHOAL_RUN_END / SHOAL_ABORT of its run.\n"
    "  --run-id ID          answer only this run (default: the run of the first STATE)\n"
    "  --quiet              do not print mission events\n"
    "  --orphan-s S         exit (code 4) after S wall seconds without traffic (default 60)\n"
    "  --orchestrator-timeout-s S  exit (code 4) after S s without a word from the orchestrator\n"
    "                       (grant, SHOAL_ALIVE, run end; the launcher passes it; default off)\n";
}

int main(int argc, char** argv) {
  using namespace shoal;
  return runtime::RunNodeMain(
      "shoal-controller", kUsage, argc, argv, {"scenario", "vehicle", "run-id", "quiet", "orphan-s"},
      [&](const runtime::Args& a) -> int {
        if ((a.Get("scenario").empty() && !a.Has("scenario-from-run")) || a.Get("vehicle").empty()) {
          throw std::invalid_argument("--scenario (or --scenario-from-run) and --vehicle are required");
        }
        const std::string vehicle = a.Get("vehicle");
        const runtime::Scenario scenario = runtime::LoadNodeScenario(a);
        controller::ControllerSetup setup = controller::LoadControllerSetup(scenario, vehicle);
        if (setup.config.mission == controller::MissionKind::kExternal) {
          std::cerr << "shoal-controller: vehicle '" << vehicle
                    << "' has controller 'external' (no built-in controller to run)\n";
          return 2;
        }
        const double orphan_s = a.GetDouble("orphan-s", 60.0);
        runtime::Bus bus(runtime::BusConfigFromArgs(a));
        controller::ControllerNode node(bus, vehicle, setup.config, setup.origin, a.Get("run-id"));
        if (!a.Flag("quiet")) {
          node.OnEvent([](std::int64_t utime, const std::string& v, const std::string& e) {
            std::printf("t=%.3f %s %s\n", static_cast<double>(utime) * 1e-6, v.c_str(), e.c_str());
            std::fflush(stdout);
          });
        }
        std::cerr << "shoal-controller " << vehicle << ": mission " << controller::MissionName(setup.config.mission)
                  << ", listening on " << controller::StateChannel(vehicle) << "\n";
        const runtime::RunWatch watch(bus, a);
        const bool ok = runtime::RunLoop(
            bus, [&](auto now) { node.Poll(now); }, [&] { return node.ended() || watch.lost(); },
            std::chrono::milliseconds(static_cast<long long>(orphan_s * 1e3)));
        if (watch.lost()) {
          std::cerr << "shoal-controller " << vehicle << ": " << watch.Describe() << "\n";
          return 4;
        }
        if (!ok) {
          std::cerr << "shoal-controller " << vehicle << ": no traffic for " << orphan_s << " s; giving up\n";
          return 4;
        }
        std::cerr << "shoal-controller " << vehicle << ": run " << node.run_id() << " ended ("
                  << (node.aborted() ? "aborted: " : "") << node.end_reason() << "); " << node.commands_sent()
                  << " commands, " << node.repeats_answered() << " repeats answered from the cache\n";
        return 0;
      });
}
