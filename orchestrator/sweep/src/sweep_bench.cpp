// `shoal bench sweep` (docs/BENCHMARKS.md, "Campaigns").
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "shoal/launcher/nodes.hpp"
#include "shoal/launcher/run.hpp"
#include "shoal/launcher/summary.hpp"
#include "shoal/runtime/node_main.hpp"
#include "shoal/sweep/results.hpp"
#include "shoal/sweep/sweep.hpp"

namespace shoal::sweep {
namespace fs = std::filesystem;

namespace {

const char* kBenchUsage =
    "usage: shoal bench sweep [--scenario FILE] [--runs N] [--jobs N] [--keep DIR]\n"
    "Runs N missions (default 8) of the scenario (default scenarios/hotbunk.yaml) as a\n"
    "campaign of N seeds, first one at a time, then --jobs at a time (default: the core\n"
    "count), and prints missions per second for both, their ratio, and the per-mission\n"
    "overhead: the sweep's own wall time per run (fork to result.json beyond what\n"
    "launcher::Run, i.e. `shoal run --embedded`, takes) as a share of that; and the time\n"
    "beyond the mission proper (run_wall_s: first grant to the end), the summary included.\n";

struct Row {
  double missions_per_s{0};
  double wall_s{0};      // mean per mission, fork to result.json
  double run_s{0};       // mean duration of launcher::Run (what `shoal run --embedded` does)
  double run_wall_s{0};  // mean mission proper (first grant to the end)
  double overhead{0};    // (wall - run) / run: the sweep's own cost
  double outside{0};     // (wall - run_wall) / run_wall: everything but the mission proper
  double cpu_s{0};       // CPU (user + system) of the children per mission
};

double ChildrenCpuS() {
  rusage u{};
  ::getrusage(RUSAGE_CHILDREN, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

Row Measure(const Campaign& c, int jobs, const std::string& out, const std::string& bin_dir) {
  fs::remove_all(out);
  fs::create_directories(out + "/runs");
  ExecOptions o;
  o.jobs = jobs;
  o.progress = false;
  o.bin_dir = bin_dir;
  std::vector<int> all;
  for (int i = 0; i < c.plan.runs(); ++i) all.push_back(i);
  const double cpu0 = ChildrenCpuS();
  const ExecResult r = Execute(c, all, out, o);
  Row row;
  row.cpu_s = r.done > 0 ? (ChildrenCpuS() - cpu0) / r.done : 0.0;
  row.missions_per_s = r.wall_s > 0 ? r.done / r.wall_s : 0.0;
  double wall = 0, run = 0, mission = 0;
  for (int i = 0; i < c.plan.runs(); ++i) {
    const std::string rd = out + "/runs/" + c.plan.RunName(i);
    RunStatus st;
    if (!ReadResult(rd, c.plan, &st, nullptr)) continue;
    std::ifstream in(rd + "/timing.json");
    std::stringstream ss;
    ss << in.rdbuf();
    wall += st.wall_s;
    run += launcher::JsonNumberField(ss.str(), "run_s", 0.0);
    mission += launcher::JsonNumberField(ss.str(), "run_wall_s", 0.0);
  }
  const double n = r.done > 0 ? r.done : 1;
  row.wall_s = wall / n;
  row.run_s = run / n;
  row.run_wall_s = mission / n;
  row.overhead = run > 0 ? (wall - run) / run : 0.0;
  row.outside = mission > 0 ? (wall - mission) / mission : 0.0;
  return row;
}

}  // namespace

int SweepBenchMain(int argc, char** argv, const std::string& bin_dir, const std::string& scenario_dir) {
  runtime::Args a(argc, argv, 3);
  if (a.Flag("help")) {
    std::cout << kBenchUsage;
    return 0;
  }
  const auto unknown = a.Unknown({"scenario", "runs", "jobs", "keep"});
  if (!unknown.empty()) {
    std::cerr << "shoal bench sweep: unknown option " << unknown.front() << "\n" << kBenchUsage;
    return launcher::kExitUsage;
  }
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  int runs = 8, jobs = cores;
  try {
    runs = static_cast<int>(a.GetInt("runs", 8));
    jobs = static_cast<int>(a.GetInt("jobs", cores));
    if (runs < 1 || jobs < 1) throw std::invalid_argument("--runs and --jobs must be >= 1");
  } catch (const std::invalid_argument& e) {
    std::cerr << "shoal bench sweep: " << e.what() << "\n";
    return launcher::kExitUsage;
  }
  const std::string scenario = fs::absolute(a.Get("scenario", scenario_dir + "/hotbunk.yaml")).string();
  const std::string dir = a.Has("keep") ? a.Get("keep") : (fs::temp_directory_path() / ("shoal-bench-sweep-" + std::to_string(::getpid()))).string();
  fs::create_directories(dir);
  const std::string file = dir + "/bench.yaml";
  std::ofstream(file) << "name: bench\nscenario: " << scenario << "\nseeds: " << runs << "\n";
  Campaign c;
  try {
    c = LoadCampaign(file, [](const runtime::Scenario& s) {
      for (const auto& v : launcher::SectionValidators()) v(s);
    });
  } catch (const runtime::ConfigError& e) {
    std::cerr << "shoal bench sweep: " << e.what() << "\n";
    return launcher::kExitUsage;
  }
  std::printf("shoal bench sweep: %d missions of %s (embedded), %d cores\n", runs, fs::path(scenario).filename().c_str(),
              cores);
  std::printf("%5s %11s %14s %12s %14s %10s %14s %15s\n", "jobs", "missions/s", "fork->result s", "shoal run s",
              "mission run s", "overhead", "beyond mission", "CPU s/mission");
  auto print = [](int j, const Row& r) {
    std::printf("%5d %11.3f %14.3f %12.3f %14.3f %9.1f%% %13.1f%% %15.3f\n", j, r.missions_per_s, r.wall_s, r.run_s,
                r.run_wall_s, 100 * r.overhead, 100 * r.outside, r.cpu_s);
  };
  const Row one = Measure(c, 1, dir + "/jobs1", bin_dir);
  print(1, one);
  const Row many = Measure(c, jobs, dir + "/jobsN", bin_dir);
  print(jobs, many);
  std::printf("overhead: the sweep's own time per run (fork, the run's scenario, scenario.yaml, result.json, the\n"
              "log's removal) over `shoal run`'s (launcher::Run: setup, mission, summary); beyond mission: all but\n"
              "the mission proper (first grant to the end), the summary's two passes over log.lcm included.\n"
              "CPU s/mission: the missions' own CPU (user + system); equal at 1 and N jobs means the runs do\n"
              "not slow each other down, so missions/s scales with the cores the machine grants.\n");
  std::printf("speed-up %d jobs / 1 job: %.2fx (target on 2 cores: >= 1.8x); overhead target: <= 5 %%\n", jobs,
              one.missions_per_s > 0 ? many.missions_per_s / one.missions_per_s : 0.0);
  if (!a.Has("keep")) fs::remove_all(dir);
  return 0;
}

}  // namespace shoal::sweep
