// Open-loop tool: CSV parsing errors (one per class) and an end-to-end run.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "shoal/vehicle/openloop.hpp"
#include "test_util.hpp"
#include "../common/error_of.hpp"

namespace shoal::vehicle {
namespace {

using vtest::ReadText;
using vtest::Tethys;

std::string ErrorOf(const std::string& csv) {
  std::istringstream in(csv);
  return testing::ErrorOf<CsvError>([&] { ParseCommandsCsv(in, "cmds.csv", Tethys()); });
}

TEST(OpenLoopCsv, SubsetOfColumnsHeldAndNeutralElsewhere) {
  std::istringstream in("# comment\ntime_s,rudder_rad\n0,0.1\n\n10,\n20,-0.1\n");
  const auto rows = ParseCommandsCsv(in, "cmds.csv", Tethys());
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(CommandAt(rows, 15.0, Tethys()).rudder_rad, 0.1);  // empty cell holds
  EXPECT_EQ(CommandAt(rows, 25.0, Tethys()).rudder_rad, -0.1);
  EXPECT_EQ(CommandAt(rows, 25.0, Tethys()).prop_omega_radps, 0.0);
  EXPECT_EQ(CommandAt(rows, 25.0, Tethys()).vbs_volume_m3, Tethys().vbs.neutral_volume_m3);
}

TEST(OpenLoopCsv, UnknownColumn) {
  EXPECT_EQ(ErrorOf("time_s,rudder_deg\n0,1\n"), "cmds.csv:1: unknown column 'rudder_deg'");
}
TEST(OpenLoopCsv, DuplicateColumn) {
  EXPECT_EQ(ErrorOf("time_s,rudder_rad,rudder_rad\n"), "cmds.csv:1: duplicate column 'rudder_rad'");
}
TEST(OpenLoopCsv, MissingTimeColumn) {
  EXPECT_EQ(ErrorOf("rudder_rad\n0.1\n"), "cmds.csv:1: header must contain a time_s column");
}
TEST(OpenLoopCsv, WrongFieldCount) {
  EXPECT_EQ(ErrorOf("time_s,rudder_rad\n0,0.1\n5,0.1,3\n"), "cmds.csv:3: expected 2 fields, got 3");
}
TEST(OpenLoopCsv, NotANumber) {
  EXPECT_EQ(ErrorOf("time_s,prop_omega_radps\n0,fast\n"),
            "cmds.csv:2: column prop_omega_radps: 'fast' is not a finite number");
}
TEST(OpenLoopCsv, TimeGoesBackwards) {
  EXPECT_EQ(ErrorOf("time_s\n5\n4\n"), "cmds.csv:3: column time_s: time goes backwards");
}
TEST(OpenLoopCsv, BadBoolean) {
  EXPECT_EQ(ErrorOf("time_s,drop_weight_released\n0,yes\n"),
            "cmds.csv:2: column drop_weight_released: 'yes' must be 0, 1, true or false");
}
TEST(OpenLoopCsv, EmptyFile) { EXPECT_EQ(ErrorOf(""), "cmds.csv:0: no header row"); }

int RunMain(std::vector<std::string> args) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return OpenLoopMain(static_cast<int>(argv.size()), argv.data());
}

std::string Temp(const std::string& name) { return std::string(SHOAL_BINARY_DIR) + "/vehicle_openloop_" + name; }

TEST(OpenLoopMain, RunsAndWritesTheTrajectory) {
  const std::string cmds = Temp("ok.csv"), traj = Temp("ok_traj.csv");
  std::ofstream(cmds) << "time_s,prop_omega_radps\n0,31.4159\n";
  ASSERT_EQ(RunMain({"shoal-openloop", "--model", vtest::TethysPath(), "--commands", cmds, "--duration", "30",
                     "--every", "1", "--out", traj}),
            0);
  std::istringstream lines(ReadText(traj));
  std::string header, row, last;
  std::getline(lines, header);
  EXPECT_EQ(header,
            "time_s,north_m,east_m,depth_m,roll_rad,pitch_rad,yaw_rad,u_mps,v_mps,w_mps,p_radps,q_radps,r_radps,speed_mps");
  int n = 0;
  while (std::getline(lines, row)) {
    last = row;
    ++n;
  }
  EXPECT_EQ(n, 31);  // t = 0 .. 30 s every 1 s
  double t = 0, north = 0;
  std::sscanf(last.c_str(), "%lf,%lf", &t, &north);
  EXPECT_NEAR(t, 30.0, 1e-9);
  // Spin-up time constant (m - X_udot) / (|X_uu| u) ~ 23 s: ~15 m in 30 s.
  EXPECT_GT(north, 12.0);
}

TEST(OpenLoopMain, BadCsvExitsWithCode2) {
  const std::string cmds = Temp("bad.csv");
  std::ofstream(cmds) << "time_s,rudder\n0,1\n";
  EXPECT_EQ(RunMain({"shoal-openloop", "--model", vtest::TethysPath(), "--commands", cmds, "--duration", "1", "--out",
                     Temp("bad_traj.csv")}),
            2);
}

TEST(OpenLoopMain, BadArgumentsExitWithCode2AndHelpWith0) {
  EXPECT_EQ(RunMain({"shoal-openloop", "--duration", "x"}), 2);
  EXPECT_EQ(RunMain({"shoal-openloop", "--model", "m.yaml"}), 2);
  EXPECT_EQ(RunMain({"shoal-openloop", "--help"}), 0);
  // Regression (issue 14): --duration 1e12 used to run and write a CSV until the disk filled.
  const std::string out = std::string(SHOAL_BINARY_DIR) + "/test_tmp/openloop_unbounded.csv";
  std::remove(out.c_str());
  EXPECT_EQ(RunMain({"shoal-openloop", "--model", vtest::TethysPath(), "--commands", "x.csv", "--duration", "1e12",
                     "--out", out}),
            2);
  EXPECT_EQ(RunMain({"shoal-openloop", "--model", vtest::TethysPath(), "--commands", "x.csv", "--duration", "1e6",
                     "--out", out}),
            2);  // 5e7 rows at the default 20 ms
  EXPECT_FALSE(std::ifstream(out).good());  // refused before anything was written
}

}  // namespace
}  // namespace shoal::vehicle
