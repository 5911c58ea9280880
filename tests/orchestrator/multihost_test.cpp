// Runs across machines (docs/MULTIHOST.md), with three network namespaces
// standing in for three machines: each has one veth into a Linux bridge in a
// fourth namespace, link-local addresses and a multicast route on its veth;
// the remote shell is `ip netns exec {host} ...`. Nothing leaves the machine.
// Every namespace name carries this process's pid (shoal-mh<pid>-*): runs
// never collide, and namespaces a crashed run left behind (pid gone) are
// deleted before the next.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <thread>

#include "../common/process.hpp"
#include "shoal/runtime/json_value.hpp"

namespace shoal {
namespace {

using testing::RunCmd;
using testing::ShoalBin;
using testing::TempDir;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr const char* kPrefix = "shoal-mh";

// Deletes namespaces of earlier runs of this test whose process is gone.
void DeleteStaleNamespaces() {
  const auto list = RunCmd("ip netns list");
  std::istringstream in(list.output);
  std::string line;
  while (std::getline(in, line)) {
    const std::string name = line.substr(0, line.find(' '));
    if (name.rfind(kPrefix, 0) != 0) continue;
    const std::string rest = name.substr(std::string(kPrefix).size());
    const long pid = std::atol(rest.c_str());
    if (pid > 0 && pid != ::getpid() && ::kill(static_cast<pid_t>(pid), 0) != 0) RunCmd("ip netns delete " + name);
  }
}

// Three hosts a, b, c on one bridged LAN. Deleted on destruction, whatever
// the test did (killing a namespace's processes first, so none outlives it).
class Lan {
 public:
  Lan() : tag_(std::string(kPrefix) + std::to_string(::getpid())) {
    DeleteStaleNamespaces();
    Teardown();  // a previous fixture of this process
    std::string cmd = "set -e; ip netns add " + ns("br") + "; ip -n " + ns("br") +
                      " link add br0 type bridge mcast_snooping 0; ip -n " + ns("br") + " link set br0 up";
    int i = 1;
    for (const char* h : {"a", "b", "c"}) {
      const std::string v = "mh" + std::to_string(::getpid() % 1000000) + h;  // <= 15 characters
      cmd += "; ip netns add " + ns(h) + "; ip link add " + v + " netns " + ns(h) + " type veth peer name " + v +
             "p netns " + ns("br") + "; ip -n " + ns(h) + " link set " + v + " name eth0" + "; ip -n " + ns(h) +
             " addr add 169.254.78." + std::to_string(i++) + "/24 dev eth0; ip -n " + ns(h) +
             " link set eth0 up multicast on; ip -n " + ns(h) + " link set lo up; ip -n " + ns(h) +
             " route add 224.0.0.0/4 dev eth0; ip -n " + ns("br") + " link set " + v + "p master br0 up";
    }
    const auto r = RunCmd(cmd);
    ok_ = r.exit_code == 0;
    setup_output_ = r.output;
  }
  ~Lan() { Teardown(); }
  Lan(const Lan&) = delete;
  Lan& operator=(const Lan&) = delete;

  bool ok() const { return ok_; }
  const std::string& setup_output() const { return setup_output_; }
  std::string ns(const std::string& host) const { return tag_ + "-" + host; }
  std::string Exec(const std::string& host, const std::string& cmd) const {
    return "ip netns exec " + ns(host) + " " + cmd;
  }
  // The pids of the processes in a host's namespace.
  std::vector<pid_t> Pids(const std::string& host) const {
    std::vector<pid_t> out;
    std::istringstream in(RunCmd("ip netns pids " + ns(host)).output);
    long p = 0;
    while (in >> p) out.push_back(static_cast<pid_t>(p));
    return out;
  }

 private:
  void Teardown() {
    for (const char* h : {"a", "b", "c", "br"}) {
      RunCmd("ip netns pids " + ns(h) + " 2>/dev/null | xargs -r kill -9; ip netns delete " + ns(h) + " 2>/dev/null");
    }
  }
  std::string tag_;
  bool ok_{false};
  std::string setup_output_;
};

std::string Comm(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/comm");
  std::string c;
  std::getline(in, c);
  return c;
}

runtime::JsonValue Summary(const std::string& dir) {
  return runtime::JsonValue::Parse(testing::ReadFile(dir + "/summary.json"));
}

std::map<std::string, std::string> Digests(const runtime::JsonValue& summary) {
  std::map<std::string, std::string> out;
  const auto* parts = summary.Find("sync") ? summary.Find("sync")->Find("participants") : nullptr;
  if (!parts) return out;
  for (const auto& [name, p] : parts->members()) out[name] = p.Find("state_digest")->text();
  return out;
}

std::string HostOf(const runtime::JsonValue& summary, const std::string& process) {
  const auto* p = summary.Find("processes") ? summary.Find("processes")->Find(process) : nullptr;
  return p && p->Find("host") ? p->Find("host")->text() : "?";
}

// A shipped scenario, short (no assertions: they are about the whole
// mission), its ../ paths made absolute.
std::string Shipped(const std::string& name, int full_duration_s, double duration_s, const std::string& extra) {
  std::string text = testing::ReadFile(std::string(SHOAL_SOURCE_DIR) + "/scenarios/" + name + ".yaml");
  text = text.substr(0, text.find("assertions:"));
  for (std::size_t p; (p = text.find(" ../")) != std::string::npos;) text.replace(p, 4, std::string(" ") + SHOAL_SOURCE_DIR + "/");
  const std::string d = "duration_s: " + std::to_string(full_duration_s);
  text.replace(text.find(d), d.size(), "duration_s: " + std::to_string(duration_s));
  return text + extra;
}

// hotbunk, its first minutes.
std::string Hotbunk(double duration_s, const std::string& extra) { return Shipped("hotbunk", 800, duration_s, extra); }

// `shoal run SCENARIO --rtf 5` on host a in the background; returns its pid
// (`ip netns exec` execs, so the pid is the launcher's).
pid_t StartLauncher(const Lan& lan, const std::string& scenario, const std::string& out) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execlp("ip", "ip", "netns", "exec", lan.ns("a").c_str(), ShoalBin().c_str(), "run", scenario.c_str(), "--quiet",
             "--rtf", "5", "--out", out.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

// Waits until host `h` runs a process named `comm` (true) or `s` seconds
// pass (the kernel keeps 15 characters of a name).
bool WaitForProcess(const Lan& lan, const std::string& h, const std::string& comm, double s) {
  const auto end = Clock::now() + std::chrono::milliseconds(static_cast<long>(s * 1e3));
  while (Clock::now() < end) {
    for (pid_t p : lan.Pids(h)) {
      if (Comm(p) == comm.substr(0, 15)) return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

class MultiHost : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!testing::IsRoot()) GTEST_SKIP() << "needs root for ip netns";
    lan_ = std::make_unique<Lan>();
    ASSERT_TRUE(lan_->ok()) << lan_->setup_output();
  }
  void TearDown() override { lan_.reset(); }
  // `shoal run` on host a (the launcher's host).
  testing::CmdResult Run(const std::string& scenario, const std::string& out, const std::string& extra = "") {
    return RunCmd(lan_->Exec("a", ShoalBin() + " run " + scenario + " --quiet --out " + out + " " + extra));
  }
  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = dir_.path() + "/" + name;
    testing::WriteFile(path, text);
    return path;
  }
  std::unique_ptr<Lan> lan_;
  TempDir dir_;
};

TEST_F(MultiHost, HotbunkOnThreeHostsGivesTheEmbeddedDigests) {
  // sv on the launcher's host a, rv (and its controller) on b, acoustics on
  // c, and sv's controller apart from its vehicle, on c. Host b has its own
  // bin dir (links to the build's), a workdir and an environment variable
  // with a space and a quote in it (the command line's quoting).
  const std::string bin = dir_.path() + "/bin-b";
  fs::create_directories(bin);
  for (const auto& e : fs::directory_iterator(std::string(SHOAL_BINARY_DIR) + "/bin")) {
    fs::create_symlink(e.path(), bin + "/" + e.path().filename().string());
  }
  const std::string scenario = Write(
      "hotbunk3.yaml",
      Hotbunk(60, "orchestrator: {remote_shell: 'ip netns exec {host} sh -c {cmd}'}\n"
                  "placement: {rv: " + lan_->ns("b") + ", acoustics: " + lan_->ns("c") +
                  ", sv-controller: " + lan_->ns("c") + "}\n"
                  "hosts:\n  " + lan_->ns("b") + ": {bin_dir: " + bin + ", workdir: /tmp, env: {SHOAL_MARK: \"a b'c\"}}\n"));
  const auto r = Run(scenario, dir_.path() + "/mh");
  ASSERT_EQ(r.exit_code, 0) << r.output << testing::ReadFile(dir_.path() + "/mh/rv.log");
  const auto emb = RunCmd(ShoalBin() + " run " + scenario + " --quiet --embedded --out " + dir_.path() + "/emb");
  ASSERT_EQ(emb.exit_code, 0) << emb.output;
  const auto mh = Summary(dir_.path() + "/mh");
  const auto digests = Digests(mh);
  EXPECT_EQ(digests.size(), 3u);
  EXPECT_EQ(digests, Digests(Summary(dir_.path() + "/emb")));
  EXPECT_EQ(HostOf(mh, "sv"), "local");
  EXPECT_EQ(HostOf(mh, "rv"), lan_->ns("b"));
  EXPECT_EQ(HostOf(mh, "rv-controller"), lan_->ns("b"));  // follows its vehicle
  EXPECT_EQ(HostOf(mh, "sv-controller"), lan_->ns("c"));  // placed apart from it
  EXPECT_EQ(HostOf(mh, "acoustics"), lan_->ns("c"));
  // The TTL followed placement (1: another host), with no flag.
  EXPECT_NE(mh.Find("lcm")->text().find("?ttl=1"), std::string::npos) << mh.Find("lcm")->text();
}

TEST_F(MultiHost, TheEnvironmentServerOnAnotherHost) {
  // yoyo in served Monterey Bay data: the vehicle on b, the environment
  // server (and the data it reads, here at the same absolute path) on c.
  const std::string scenario = Write(
      "yoyo3.yaml", Shipped("yoyo", 900, 30, "orchestrator: {remote_shell: 'ip netns exec {host} sh -c {cmd}'}\n"
                                             "placement: {tethys: " + lan_->ns("b") + ", environment: " +
                                             lan_->ns("c") + "}\n"));
  const auto r = Run(scenario, dir_.path() + "/yoyo");
  ASSERT_EQ(r.exit_code, 0) << r.output << testing::ReadFile(dir_.path() + "/yoyo/environment.log");
  const auto emb = RunCmd(ShoalBin() + " run " + scenario + " --quiet --embedded --out " + dir_.path() + "/emb");
  ASSERT_EQ(emb.exit_code, 0) << emb.output;
  const auto mh = Summary(dir_.path() + "/yoyo");
  EXPECT_EQ(Digests(mh).size(), 2u);
  EXPECT_EQ(Digests(mh), Digests(Summary(dir_.path() + "/emb")));
  EXPECT_EQ(HostOf(mh, "environment"), lan_->ns("c"));
  EXPECT_EQ(HostOf(mh, "tethys"), lan_->ns("b"));
}

TEST_F(MultiHost, AOneSecondRouteFlapIsSurvived) {
  // rv on host b loses its multicast route for 1 s mid-run: its sends fail
  // (ENETUNREACH), are counted as lost datagrams and recovered once the
  // route is back. Paced (--rtf 20) so the flap falls inside the run.
  // Placed from the command line (the shipped scenario unchanged but for its length).
  const std::string scenario = Write("flap.yaml", Hotbunk(100, "orchestrator: {hard_timeout_s: 5}\n"));
  std::thread flap([&] {
    // Once the run is going: controllers start last, the orchestrator after them.
    EXPECT_TRUE(WaitForProcess(*lan_, "b", "shoal-controller", 20.0));
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    RunCmd("ip -n " + lan_->ns("b") + " route del 224.0.0.0/4 dev eth0; sleep 1; ip -n " + lan_->ns("b") +
           " route add 224.0.0.0/4 dev eth0");
  });
  const auto r = Run(scenario, dir_.path() + "/flap",
                     "--rtf 20 --place rv=" + lan_->ns("b") + " --remote-shell 'ip netns exec {host} sh -c {cmd}'");
  flap.join();
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto s = Summary(dir_.path() + "/flap");
  const auto* rv = s.Find("sync")->Find("participants")->Find("rv");
  EXPECT_GT(std::stol(rv->Find("send_failures")->text()), 0) << "the flap did not happen inside the run";
  const auto emb = RunCmd(ShoalBin() + " run " + scenario + " --quiet --embedded --out " + dir_.path() + "/emb");
  ASSERT_EQ(emb.exit_code, 0) << emb.output;
  EXPECT_EQ(Digests(s), Digests(Summary(dir_.path() + "/emb")));
}

TEST_F(MultiHost, APartitionLongerThanTheTimeoutAbortsNamingTheHost) {
  // Host b loses its route for good: rv is alive but silent; the
  // orchestrator's timeout message gets the culprit's host appended.
  const std::string scenario = Write(
      "part.yaml", Hotbunk(800, "orchestrator: {hard_timeout_s: 3, remote_shell: 'ip netns exec {host} sh -c {cmd}'}\n"
                                "placement: {rv: " + lan_->ns("b") + "}\n"));
  std::thread cut([&] {
    EXPECT_TRUE(WaitForProcess(*lan_, "b", "shoal-controller", 20.0));
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    RunCmd("ip -n " + lan_->ns("b") + " route del 224.0.0.0/4 dev eth0");
  });
  const auto r = Run(scenario, dir_.path() + "/part", "--rtf 5");
  cut.join();
  EXPECT_EQ(r.exit_code, 4) << r.output;
  const auto sum = Summary(dir_.path() + "/part");
  const std::string reason = sum.Find("abort_reason")->text();
  EXPECT_NE(reason.find("'rv'"), std::string::npos) << reason;
  EXPECT_NE(reason.find("runs on host " + lan_->ns("b")), std::string::npos) << reason;
  ASSERT_NE(sum.Find("culprit_host"), nullptr) << reason;
  EXPECT_EQ(sum.Find("culprit_host")->text(), lan_->ns("b"));
}

TEST_F(MultiHost, KillingEveryProcessOfAHostAbortsAtOnceNamingTheHost) {
  // hard_timeout_s 30: a silence timeout would take 30 s; the launcher sees
  // its remote shells die and aborts at once.
  const std::string scenario =
      Write("kill.yaml", Hotbunk(800, "orchestrator: {hard_timeout_s: 30, remote_shell: 'ip netns exec {host} sh -c {cmd}'}\n"
                                      "placement: {rv: " + lan_->ns("b") + "}\n"));
  const pid_t launcher = StartLauncher(*lan_, scenario, dir_.path() + "/kill");
  ASSERT_TRUE(WaitForProcess(*lan_, "b", "shoal-vehicle", 20.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const auto t_kill = Clock::now();
  for (pid_t p : lan_->Pids("b")) ::kill(p, SIGKILL);
  int st = 0;
  ::waitpid(launcher, &st, 0);
  const double s = std::chrono::duration<double>(Clock::now() - t_kill).count();
  std::printf("launcher exited %.2f s after every process of host b was killed\n", s);
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 4) << st;
  EXPECT_LT(s, 10.0);  // far below hard_timeout_s (30 s): the death was seen, not timed out
  const auto sum = Summary(dir_.path() + "/kill");
  const std::string reason = sum.Find("abort_reason")->text();
  EXPECT_NE(reason.find("on host " + lan_->ns("b")), std::string::npos) << reason;
  EXPECT_NE(reason.find("killed by signal 9"), std::string::npos) << reason;
  ASSERT_NE(sum.Find("culprit_host"), nullptr) << reason;
  EXPECT_EQ(sum.Find("culprit_host")->text(), lan_->ns("b"));
  EXPECT_EQ(HostOf(sum, "rv"), lan_->ns("b"));
}

// The remote shell here is a relay like ssh: `setsid --wait` forks the node
// into a session of its own and waits for it; killing the relay leaves the
// node running, as killing an ssh client leaves the remote command running.
const char* kRelayShell = "ip netns exec {host} setsid --wait sh -c {cmd}";

TEST_F(MultiHost, ARemoteNodeExitsWhenItsRemoteShellIsKilled) {
  const std::string scenario = Write(
      "relay.yaml", Hotbunk(800, std::string("orchestrator: {hard_timeout_s: 30, orphan_s: 2, remote_shell: '") +
                                     kRelayShell + "'}\nplacement: {rv: " + lan_->ns("b") + "}\n"));
  const pid_t launcher = StartLauncher(*lan_, scenario, dir_.path() + "/relay");
  ASSERT_TRUE(WaitForProcess(*lan_, "b", "shoal-vehicle", 20.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  for (pid_t p : lan_->Pids("b")) {
    if (Comm(p) == "setsid") ::kill(p, SIGKILL);
  }
  int st = 0;
  ::waitpid(launcher, &st, 0);
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 4) << st;
  // The node outlived its relay; it hears the run end (or nothing) and exits.
  const auto end = Clock::now() + std::chrono::seconds(2 + 3);
  while (!lan_->Pids("b").empty() && Clock::now() < end) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_TRUE(lan_->Pids("b").empty()) << "processes left on host b";
  const std::string reason = Summary(dir_.path() + "/relay").Find("abort_reason")->text();
  EXPECT_NE(reason.find("on host " + lan_->ns("b")), std::string::npos) << reason;
}

TEST_F(MultiHost, ARemoteNodeExitsByItselfWhenTheLauncherIsKilled) {
  // SIGKILL to the launcher: its local children die with it (PDEATHSIG),
  // the orchestrator among them; the remote nodes, behind their relays,
  // stop hearing the orchestrator and exit after orchestrator.orphan_s.
  const std::string scenario = Write(
      "orphan.yaml", Hotbunk(800, std::string("orchestrator: {hard_timeout_s: 30, orphan_s: 2, remote_shell: '") +
                                      kRelayShell + "'}\nplacement: {rv: " + lan_->ns("b") + "}\n"));
  const pid_t launcher = StartLauncher(*lan_, scenario, dir_.path() + "/orphan");
  ASSERT_TRUE(WaitForProcess(*lan_, "b", "shoal-vehicle", 20.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ::kill(launcher, SIGKILL);  // `ip netns exec` execs, so this is the launcher itself
  int st = 0;
  ::waitpid(launcher, &st, 0);
  const auto t_kill = Clock::now();
  const auto end = t_kill + std::chrono::seconds(2 + 3);
  while (!lan_->Pids("b").empty() && Clock::now() < end) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const double s = std::chrono::duration<double>(Clock::now() - t_kill).count();
  std::printf("host b empty %.2f s after the launcher was killed (orphan_s 2)\n", s);
  EXPECT_TRUE(lan_->Pids("b").empty()) << "processes left on host b";
  const std::string log = testing::ReadFile(dir_.path() + "/orphan/rv.log");
  EXPECT_NE(log.find("no word from the orchestrator"), std::string::npos) << log;
}

TEST_F(MultiHost, ARemoteVehicleRunsWithoutTheScenarioOrModelOnItsHost) {
  // The scenario and its model sit in a folder that host b cannot see: its
  // remote shell mounts an empty tmpfs over the folder (a mount namespace of
  // its own) and checks that the scenario is gone before it starts the node.
  // rv gets both from the launcher over LCM at join time.
  const std::string folder = dir_.path() + "/files";
  fs::create_directories(folder + "/models");
  fs::copy_file(std::string(SHOAL_SOURCE_DIR) + "/vehicle/models/tethys.yaml", folder + "/models/tethys.yaml");
  std::string text = Hotbunk(60, "");
  for (std::size_t p; (p = text.find(std::string(SHOAL_SOURCE_DIR) + "/vehicle/models/tethys.yaml")) != std::string::npos;) {
    text.replace(p, std::string(SHOAL_SOURCE_DIR).size() + std::string("/vehicle/models/tethys.yaml").size(),
                 "models/tethys.yaml");
  }
  const std::string scenario = folder + "/hidden.yaml";
  testing::WriteFile(scenario, text + "orchestrator: {remote_shell: 'ip netns exec {host} unshare -m sh -c ''mount -t tmpfs none " +
                                   folder + " && test ! -e " + scenario + " && exec sh -c \"$1\"'' sh {cmd}'}\n"
                                   "placement: {rv: " + lan_->ns("b") + "}\n");
  const auto r = Run(scenario, dir_.path() + "/hidden");
  ASSERT_EQ(r.exit_code, 0) << r.output << testing::ReadFile(dir_.path() + "/hidden/rv.log");
  const auto emb = RunCmd(ShoalBin() + " run " + scenario + " --quiet --embedded --out " + dir_.path() + "/emb");
  ASSERT_EQ(emb.exit_code, 0) << emb.output;
  EXPECT_EQ(Digests(Summary(dir_.path() + "/hidden")), Digests(Summary(dir_.path() + "/emb")));
  EXPECT_EQ(HostOf(Summary(dir_.path() + "/hidden"), "rv"), lan_->ns("b"));
}

TEST_F(MultiHost, PreflightNamesAHostWithoutAMulticastRoute) {
  RunCmd("ip -n " + lan_->ns("c") + " route del 224.0.0.0/4 dev eth0");
  const std::string scenario =
      Write("pre.yaml", Hotbunk(60, "orchestrator: {remote_shell: 'ip netns exec {host} sh -c {cmd}'}\n"
                                    "placement: {rv: " + lan_->ns("b") + ", acoustics: " + lan_->ns("c") + "}\n"));
  const auto t0 = Clock::now();
  const auto r = Run(scenario, dir_.path() + "/pre");
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  std::printf("preflight failed after %.2f s\n", s);
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("host " + lan_->ns("c") + ": it has no multicast route"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("host " + lan_->ns("b") + ":"), std::string::npos) << r.output;  // b is fine
  EXPECT_LT(s, 10.0);  // not a join timeout
}

TEST_F(MultiHost, PreflightNamesAHostWithoutShoal) {
  const std::string scenario =
      Write("nobin.yaml", Hotbunk(60, "orchestrator: {remote_shell: 'ip netns exec {host} sh -c {cmd}'}\n"
                                      "placement: {rv: " + lan_->ns("b") + "}\nhosts:\n  " + lan_->ns("b") +
                                      ": {bin_dir: /nonexistent/shoal/bin}\n"));
  const auto r = Run(scenario, dir_.path() + "/nobin");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("host " + lan_->ns("b") + ": the probe did not run there"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("/nonexistent/shoal/bin"), std::string::npos) << r.output;
  // A partial install: `shoal` is there, shoal-vehicle is not.
  const std::string partial = dir_.path() + "/partial";
  fs::create_directories(partial);
  fs::create_symlink(ShoalBin(), partial + "/shoal");
  const std::string scenario2 =
      Write("partial.yaml", Hotbunk(60, "orchestrator: {remote_shell: 'ip netns exec {host} sh -c {cmd}'}\n"
                                        "placement: {rv: " + lan_->ns("b") + "}\nhosts:\n  " + lan_->ns("b") +
                                        ": {bin_dir: " + partial + "}\n"));
  const auto r2 = Run(scenario2, dir_.path() + "/partial-run");
  EXPECT_EQ(r2.exit_code, 3) << r2.output;
  EXPECT_NE(r2.output.find("host " + lan_->ns("b") + ": a node executable is missing there"), std::string::npos)
      << r2.output;
  EXPECT_NE(r2.output.find(partial + "/shoal-vehicle"), std::string::npos) << r2.output;
}

TEST_F(MultiHost, PlacementMistakesAreBadInput) {
  const auto bad = [&](const std::string& extra, const std::string& flags, const std::string& want) {
    const std::string scenario = Write("bad.yaml", Hotbunk(60, extra));
    const auto r = Run(scenario, dir_.path() + "/bad", flags);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find(want), std::string::npos) << r.output;
  };
  bad("placement: {rvv: hb}\n", "", "placement.rvv: is not a node of this run");
  bad("", "--place rvv=hb", "--place rvv: is not a node of this run");
  bad("", "--place rv=hb --remote-shell 'ssh {host}'", "--remote-shell must contain {host} and {cmd}");
  bad("", "--place rv=hb --remote-shell 'ssh {host} {cmd} {x}'", "--remote-shell: orchestrator.remote_shell: unknown placeholder {x}");
  bad("placement: {rv: hb}\n", "--lcm-ttl 0", "--lcm-ttl 0 keeps multicast on this host, but rv on hb");
  bad("placement: {rv: hb}\nhosts: {hc: {workdir: /tmp}}\n", "", "no node of this run is placed on host 'hc'");
  bad("orchestrator: {remote_shell: 'ssh {host}'}\n", "", "must contain {cmd}");
  bad("orchestrator: {remote_shell: 'ssh {host} {cmd} {where}'}\n", "", "unknown placeholder {where}");
}

}  // namespace
}  // namespace shoal
