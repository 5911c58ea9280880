// The environment server protocol over memq:// (no network, no
// orchestrator): cell messages round-trip bit-exact, the server answers and
// names bad input, the client interpolates locally and re-requests lost answers.
#include <gtest/gtest.h>

#include <map>

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>

#include <shoal/env_cell_t.hpp>
#include <shoal/env_pointcloud_request_t.hpp>
#include <shoal/env_pointcloud_t.hpp>
#include <shoal/env_request_t.hpp>

#include "shoal/world/random.hpp"
#include "shoal/environment/binary_format.hpp"
#include "shoal/environment/env_client.hpp"
#include "shoal/environment/environment_node.hpp"
#include "shoal/environment/error.hpp"
#include "shoal/environment/loaders.hpp"
#include "shoal/environment/protocol.hpp"
#include "shoal/runtime/scenario.hpp"
#include "served_util.hpp"
#include "test_util.hpp"

namespace shoal::environment {
namespace {

using runtime::WallClock;
using test::Memq;
using test::Pump;
using test::ScenarioWith;

// Exit code and combined output of a shell command.
std::pair<int, std::string> RunProcess(const std::string& cmd) {
  std::pair<int, std::string> r{-1, ""};
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.second.append(buf, n);
  const int st = ::pclose(p);
  r.first = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

shoal::env_request_t Request(const std::string& run, const std::string& sender, std::int64_t id, double lat,
                             double lon, double depth_m, std::int64_t utime) {
  shoal::env_request_t r{};
  r.utime = utime;
  r.run_id = run;
  r.sender = sender;
  r.request_id = id;
  r.lat_deg = lat;
  r.lon_deg = lon;
  r.depth_m = depth_m;
  return r;
}

TEST(EnvProtocol, CellMessagesRoundTripBitExact) {
  // Cells with NaN corners, points on faces and outside the grid; every
  // point in the decoded cell interpolates to the same bits as the grid.
  const Grid g = test::SyntheticGrid(4, 6, 7, 8, 5, 0.1);
  const world::CounterRng rng(11, "server_test", "points");
  int inside = 0;
  for (std::uint64_t i = 0; i < 2000; ++i) {
    const auto u = [&](std::uint64_t k, double lo, double hi) { return lo + (hi - lo) * rng.Uniform(0, 8 * i + k); };
    // 10 % outside each axis; some exactly on grid lines.
    Position p{u(0, g.lat_deg().front() - 0.01, g.lat_deg().back() + 0.01),
               u(1, g.lon_deg().front() - 0.01, g.lon_deg().back() + 0.01),
               u(2, g.depth_m().front() - 0.5, g.depth_m().back() + 0.5)};
    if (i % 7 == 0) p.depth_m = g.depth_m()[i % g.depth_m().size()];
    if (i % 11 == 0) p.lat_deg = g.lat_deg()[i % g.lat_deg().size()];
    const double t = u(3, -100.0, g.time_s().back() + 100.0);
    const Cell cell = ExtractCell(g, p, t);
    shoal::env_cell_t m{};
    m.sender = "environment";
    FillCellMessage(cell, g.variables(), &m);
    std::vector<std::uint8_t> buf(static_cast<std::size_t>(m.getEncodedSize()));
    ASSERT_EQ(m.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
    shoal::env_cell_t back{};
    ASSERT_EQ(back.decode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
    const Cell c2 = CellFromMessage(back);
    ASSERT_TRUE(c2.Contains(p, t));
    const Sample a = Interpolate(g, p, t);
    const Sample b = InterpolateCell(c2, p, t);
    ASSERT_EQ(a.flags, b.flags) << i;
    for (int v = 0; v < g.num_variables(); ++v) ASSERT_EQ(world::Bits(a[v]), world::Bits(b[v])) << "point " << i << " var " << v;
    if (!(cell.flags & kOutsideGrid)) ++inside;
  }
  EXPECT_GT(inside, 1000);  // most points exercised the corner path, not only outside cells
  EXPECT_EQ(VariablesFromMessage(shoal::env_cell_t{}).size(), 0u);
}

TEST(EnvProtocol, InconsistentCellMessageIsRejectedWithReason) {
  shoal::env_cell_t m{};
  m.sender = "environment";
  m.request_id = 7;
  m.num_variables = 2;
  m.names = {"a", "b"};
  m.standard_names = {"", ""};
  m.units = {"", ""};
  m.num_values = 3;  // must be 2 * 8 * 2
  m.values = {1, 2, 3};
  try {
    CellFromMessage(m);
    FAIL() << "no exception";
  } catch (const EnvironmentError& e) {
    EXPECT_NE(std::string(e.what()).find("request 7"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("num_values 3, expected 32"), std::string::npos) << e.what();
  }
}

TEST(EnvProtocol, WaterMappingEastNorthUpToNedAndNoDataToStillWater) {
  std::vector<VariableInfo> vars = {{"u", std::string(standard_name::kCurrentEast), "m s-1"},
                                    {"v", std::string(standard_name::kCurrentNorth), "m s-1"},
                                    {"w", std::string(standard_name::kCurrentUp), "m s-1"},
                                    {"T", "sea_water_potential_temperature", "degC"},
                                    {"rho", std::string(kDensityStandardName), "kg m-3"}};
  const WaterVariables wv = WaterVariables::Find(vars);
  EXPECT_EQ(wv.temperature, 3);  // alias of sea_water_temperature
  EXPECT_EQ(wv.salinity, -1);
  Sample s;
  s.num_variables = 5;
  s.values[0] = -1.0;  // east
  s.values[1] = 0.5;   // north
  s.values[2] = 0.1;   // up
  s.values[3] = 12.5;
  s.values[4] = 1026.5;
  LocalWater w = ToLocalWater(s, wv, 1025.0);
  EXPECT_EQ(w.current_ned_mps, Eigen::Vector3d(0.5, -1.0, -0.1));
  EXPECT_EQ(w.temperature_degc, 12.5);
  EXPECT_EQ(w.density_kgpm3, 1026.5);
  EXPECT_TRUE(std::isnan(w.salinity_psu));  // not in the data
  // Outside the data: still water, default density, NaN science.
  for (int v = 0; v < 5; ++v) s.values[static_cast<std::size_t>(v)] = std::nan("");
  w = ToLocalWater(s, wv, 1025.0);
  EXPECT_EQ(w.current_ned_mps, Eigen::Vector3d::Zero());
  EXPECT_FALSE(std::signbit(w.current_ned_mps.z()));
  EXPECT_EQ(w.density_kgpm3, 1025.0);
  EXPECT_TRUE(std::isnan(w.temperature_degc));
}

TEST(EnvServer, AnswersACellRequestOnTheVehiclesChannel) {
  runtime::Bus bus(Memq());
  const auto scenario = ScenarioWith("answers", test::kMontereyDir + "underwater_currents.csv");
  EnvironmentNode server(bus, scenario, "run-a");
  std::vector<shoal::env_cell_t> got;
  bus.Subscribe<shoal::env_cell_t>("tethys.ENV", [&](const shoal::env_cell_t& m, const std::string&) {
    got.push_back(m);
  });
  bus.Publish(kRequestChannel, Request("run-a", "tethys", 42, 0.001, -0.002, 50.0, 5'000'000));
  Pump(bus, [&] { return !got.empty(); });
  ASSERT_EQ(got.size(), 1u);
  const auto& m = got[0];
  EXPECT_EQ(m.request_id, 42);
  EXPECT_EQ(m.utime, 5'000'000);
  EXPECT_EQ(m.run_id, "run-a");
  EXPECT_EQ(m.sender, "environment");
  EXPECT_EQ(m.dataset, test::kMontereyDir + "underwater_currents.csv");
  ASSERT_EQ(m.num_variables, 2);
  EXPECT_EQ(m.standard_names[0], standard_name::kCurrentEast);
  EXPECT_EQ(m.num_values, 32);
  // The data spans depth 0..100 (altitude 0, -100), t 0..80 s in 10 s slices.
  EXPECT_EQ(m.span_lo[0], 0.0);
  EXPECT_EQ(m.span_hi[0], 10.0);
  EXPECT_EQ(m.span_lo[1], 0.0);
  EXPECT_EQ(m.span_hi[1], 100.0);
  const Cell c = CellFromMessage(m);
  const Sample s = InterpolateCell(c, {0.001, -0.002, 50.0}, 5.0);
  EXPECT_EQ(s[0], -1.0);
  EXPECT_EQ(s[1], 0.5);
  EXPECT_EQ(server.stats().cells_sent, 1);
}

TEST(EnvServer, UnknownRunIsWarnedOnceAndNotAnswered) {
  runtime::Bus bus(Memq());
  const auto scenario = ScenarioWith("foreign", test::kMontereyDir + "underwater_currents.csv");
  EnvironmentNode server(bus, scenario, "run-a");
  int answers = 0;
  bus.Subscribe<shoal::env_cell_t>("tethys.ENV", [&](const shoal::env_cell_t&, const std::string&) { ++answers; });
  testing::internal::CaptureStderr();
  for (int i = 0; i < 3; ++i) bus.Publish(kRequestChannel, Request("run-b", "tethys", i, 0, 0, 10, 0));
  shoal::env_pointcloud_request_t pc{};
  pc.run_id = "run-b";
  pc.sender = "viewer";
  bus.Publish(kPointCloudRequestChannel, pc);
  Pump(bus, [&] { return server.stats().foreign_run == 4; });
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(server.stats().foreign_run, 4);
  EXPECT_EQ(answers, 0);
  EXPECT_EQ(server.stats().point_clouds, 0);
  // One line, naming the unknown run and the one served.
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_NE(err.find("unknown run 'run-b'"), std::string::npos) << err;
  EXPECT_NE(err.find("'run-a'"), std::string::npos) << err;
  // The server still serves its own run.
  bus.Publish(kRequestChannel, Request("run-a", "tethys", 9, 0, 0, 10, 0));
  Pump(bus, [&] { return answers == 1; });
  EXPECT_EQ(answers, 1);
}

void ExpectLoadError(const runtime::Scenario& s, const std::string& needle1, const std::string& needle2) {
  runtime::Bus bus(Memq());
  try {
    EnvironmentNode server(bus, s, "run");
    FAIL() << "no exception";
  } catch (const EnvironmentError& e) {
    EXPECT_NE(std::string(e.what()).find(needle1), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle2), std::string::npos) << e.what();
  }
}

TEST(EnvServerBadInput, MissingFileIsNamed) {
  const std::string missing = test::TempPath("no_such_ocean.csv");
  ExpectLoadError(ScenarioWith("missing", missing), missing, "cannot open");
}

TEST(EnvServerBadInput, WrongFormatIsNamed) {
  const std::string junk = test::WriteText("ocean.dat", "this is not ocean data\n");
  ExpectLoadError(ScenarioWith("junk", junk), junk, "unrecognised ocean-data format");
}

TEST(EnvServerBadInput, MalformedCsvNamesFileAndLine) {
  const std::string bad = test::WriteText(
      "bad.csv", "elapsed_time_second,latitude_degree,longitude_degree,depth_meter,sea_water_temperature_degC\n"
                 "0,0,0,0,5\n0,0,zz,10,5\n");
  ExpectLoadError(ScenarioWith("badcsv", bad), bad + ":3:", "zz");
}

TEST(EnvServerBadInput, ScenarioWithoutOceanDataIsNamed) {
  const auto s = runtime::LoadScenario(test::WriteText("nodata.yaml", "name: nodata\nduration_s: 1\n"));
  ExpectLoadError(s, "nodata.yaml", "world.ocean_data is empty");
}

TEST(EnvServerBadInput, ServeExitsTwoNamingTheFile) {
  const std::string missing = test::TempPath("gone.nc");
  const std::string yaml =
      test::WriteText("serve.yaml", "name: serve\nduration_s: 1\nworld: {ocean_data: \"" + missing + "\"}\n");
  const Subcommand serve = ServeSubcommand();
  std::ostringstream out, err;
  EXPECT_EQ(serve.run({"--scenario", yaml, "--run-id", "r1"}, out, err), 2);
  EXPECT_NE(err.str().find(missing), std::string::npos) << err.str();
  std::ostringstream out2, err2;
  EXPECT_EQ(serve.run({"--scenario", yaml}, out2, err2), 2);  // no run id
  EXPECT_NE(err2.str().find("--run-id"), std::string::npos) << err2.str();
  std::ostringstream out3, err3;
  EXPECT_EQ(serve.run({"--scenario", yaml, "--run-id", "r", "--bogus", "1"}, out3, err3), 2);
  EXPECT_NE(err3.str().find("unknown option --bogus"), std::string::npos) << err3.str();
  EXPECT_NE(serve.help.find("--lcm-port"), std::string::npos);
}

TEST(EnvServer, PointCloudOnRequestHoldsEveryGridPointWithData) {
  runtime::Bus bus(Memq());
  const std::string path = test::kMonterey;
  EnvironmentNode server(bus, ScenarioWith("cloud", path, 36.807, -121.824), "run-a");
  std::map<std::int64_t, PointCloudAssembler> clouds;
  std::size_t pages = 0;
  bus.Subscribe<shoal::env_pointcloud_t>(kPointCloudChannel, [&](const shoal::env_pointcloud_t& m, const std::string&) {
    ++pages;
    EXPECT_LE(m.num_points, kPointCloudPagePoints);
    EXPECT_TRUE(clouds.try_emplace(m.request_id, m.request_id).first->second.Add(m)) << m.request_id << " " << m.page;
  });
  shoal::env_pointcloud_request_t r{};
  r.run_id = "run-a";
  r.sender = "viewer";
  r.request_id = 3;
  r.variable = "sea_water_temperature";  // single_page false (the default): every page
  bus.Publish(kPointCloudRequestChannel, r);
  r.request_id = 4;
  r.variable = "no_such_thing";
  bus.Publish(kPointCloudRequestChannel, r);
  r.request_id = 5;
  r.variable = "sea_water_salinity";
  r.max_points = 1000;
  bus.Publish(kPointCloudRequestChannel, r);
  auto all_complete = [&] {
    if (clouds.size() != 3) return false;
    for (const auto& [id, c] : clouds) {
      if (!c.complete()) return false;
    }
    return true;
  };
  Pump(bus, all_complete);
  ASSERT_TRUE(all_complete());
  const Grid& g = server.grid();
  const int var = g.Find("sea_water_temperature");
  std::size_t valid = 0;
  for (std::size_t i = 0; i < g.num_points(); ++i) valid += !std::isnan(g.data()[i * g.num_variables() + var]);
  const auto t = clouds.at(3).Cloud();
  EXPECT_EQ(t.request_id, 3);
  EXPECT_EQ(t.requester, "viewer");
  EXPECT_EQ(t.units, "degC");
  EXPECT_EQ(t.stride[0], 1);
  ASSERT_EQ(static_cast<std::size_t>(t.num_points), valid);
  EXPECT_LT(valid, g.num_points());  // the NaN (land, seabed) points are left out
  EXPECT_EQ(pages, (valid + kPointCloudPagePoints - 1) / kPointCloudPagePoints + 2);  // + one page each for 4, 5
  for (std::size_t i = 0; i < valid; i += 97) {
    const Position p{t.lat_deg[i], t.lon_deg[i], t.depth_m[i]};
    EXPECT_EQ(t.value[i], static_cast<float>(Interpolate(g, p, 0.0, var)));
  }
  const auto unknown = clouds.at(4).Cloud();
  EXPECT_EQ(unknown.num_points, 0);
  EXPECT_NE(unknown.error.find("no_such_thing"), std::string::npos);
  const auto few = clouds.at(5).Cloud();
  EXPECT_LE(few.num_points, 1000);
  EXPECT_GT(few.num_points, 0);
  EXPECT_EQ(few.stride[1], 3);  // 36 x 36 x 16: stride 2 gives 18 x 18 x 8 = 2592 > 1000, 3 gives 12 x 12 x 6 = 864
}

// Over udpm a lost datagram loses one page: the viewer asks for the missing
// pages by number and ends with exactly the cloud a loss-free request gives.
TEST(EnvServer, LostPointCloudPagesAreAskedForAgainByNumber) {
  runtime::Bus bus(Memq());
  EnvironmentNode server(bus, ScenarioWith("cloud", test::kMonterey, 36.807, -121.824), "run-a");
  PointCloudAssembler lossy(7), clean(8);
  int dropped = 0;
  bus.Subscribe<shoal::env_pointcloud_t>(kPointCloudChannel, [&](const shoal::env_pointcloud_t& m, const std::string&) {
    if (m.request_id == 7 && (m.page == 1 || m.page == 3) && dropped < 2) {
      ++dropped;  // lost on the way
      return;
    }
    (m.request_id == 7 ? lossy : clean).Add(m);
  });
  shoal::env_pointcloud_request_t r{};
  r.run_id = "run-a";
  r.sender = "viewer";
  r.variable = "sea_water_temperature";
  r.request_id = 8;
  bus.Publish(kPointCloudRequestChannel, r);
  r.request_id = 7;
  bus.Publish(kPointCloudRequestChannel, r);
  Pump(bus, [&] { return clean.complete() && lossy.Missing().size() == 2; });
  ASSERT_EQ(lossy.Missing(), (std::vector<int>{1, 3}));
  EXPECT_FALSE(lossy.complete());
  r.single_page = true;
  for (const int page : lossy.Missing()) {
    r.page = page;
    bus.Publish(kPointCloudRequestChannel, r);
  }
  Pump(bus, [&] { return lossy.complete(); });
  ASSERT_TRUE(lossy.complete());
  const auto a = lossy.Cloud(), b = clean.Cloud();
  EXPECT_EQ(a.num_points, b.num_points);
  EXPECT_EQ(a.lat_deg, b.lat_deg);
  EXPECT_EQ(a.depth_m, b.depth_m);
  EXPECT_EQ(a.value, b.value);
  // A page that does not exist is answered with a reason, not silence.
  PointCloudAssembler none(9);
  bus.Subscribe<shoal::env_pointcloud_t>(kPointCloudChannel, [&](const shoal::env_pointcloud_t& m, const std::string&) {
    if (m.request_id == 9) none.Add(m);
  });
  r.request_id = 9;
  r.page = 999;
  bus.Publish(kPointCloudRequestChannel, r);
  Pump(bus, [&] { return none.complete(); });
  ASSERT_TRUE(none.complete());
  EXPECT_NE(none.Cloud().error.find("page 999 does not exist"), std::string::npos) << none.Cloud().error;
  // Pages of another request, or that disagree with those taken, are refused.
  shoal::env_pointcloud_t other = b;
  other.request_id = 8;
  EXPECT_FALSE(PointCloudAssembler(7).Add(other));
  EXPECT_FALSE(PointCloudAssembler(8, "another_viewer").Add(other));  // same id, someone else's request
  EXPECT_TRUE(PointCloudAssembler(8, "viewer").Add(other));
  auto pages = PointCloudPages(b, 100);
  PointCloudAssembler mixed(8);
  EXPECT_TRUE(mixed.Add(pages[0]));
  pages[1].total_points += 1;
  EXPECT_FALSE(mixed.Add(pages[1]));
  EXPECT_EQ(mixed.Missing().size(), pages.size() - 1);
}

TEST(EnvServer, ServesTheBinaryFormatMemoryMapped) {
  const std::string bin = test::TempPath("currents.bin");
  ConvertToBinary(test::kMontereyDir + "minimal_time_varying.csv", bin);
  runtime::Bus bus(Memq());
  EnvironmentNode server(bus, ScenarioWith("bin", bin), "run-a");
  EXPECT_EQ(server.grid().time_s().size(), 2u);  // T = 5 C at t = 0, 10 C at t = 10 s
  EXPECT_EQ(server.grid().Find("sea_water_temperature"), 0);
}

TEST(EnvServer, HugePageCopyServesTheSameValues) {
  const std::string bin = test::TempPath("monterey.bin");
  ConvertToBinary(test::kMonterey, bin);
  const Grid mapped = LoadServedData(bin);     // default: mapped in place
  const Grid huge = LoadServedData(bin, 1);    // any size: copied (huge pages where THP allows)
  EXPECT_NE(mapped.data(), huge.data());
  for (std::size_t i = 0; i < mapped.num_values(); ++i) ASSERT_EQ(world::Bits(mapped.data()[i]), world::Bits(huge.data()[i])) << i;
}

TEST(EnvServerProcess, ServeHelpAndExitCodes) {
  const std::string bin = std::string(SHOAL_BINARY_DIR) + "/bin/shoal-environment";
  const auto help = RunProcess(bin + " serve --help");
  EXPECT_EQ(help.first, 0);
  EXPECT_NE(help.second.find("--scenario FILE --run-id ID"), std::string::npos) << help.second;
  EXPECT_NE(help.second.find("--lcm-group"), std::string::npos) << help.second;
  const auto top = RunProcess(bin + " --help");
  EXPECT_NE(top.second.find("serve --scenario"), std::string::npos) << top.second;
  const std::string missing = test::TempPath("absent.csv");
  const std::string yaml =
      test::WriteText("proc.yaml", "name: proc\nduration_s: 1\nworld: {ocean_data: \"" + missing + "\"}\n");
  const auto bad = RunProcess(bin + " serve --scenario " + yaml + " --run-id r");
  EXPECT_EQ(bad.first, 2);
  EXPECT_NE(bad.second.find(missing + ": cannot open"), std::string::npos) << bad.second;
}

// The client alone against the server: first sample asks, later samples in
// the same cell are local; a lost answer is re-requested and changes nothing.
TEST(EnvClient, InterpolatesLocallyAndMatchesTheServerGridBitForBit) {
  runtime::Bus bus(Memq());
  const double lat0 = 36.807, lon0 = -121.824;
  EnvironmentNode server(bus, ScenarioWith("client", test::kMonterey, lat0, lon0), "run-a");
  const world::LocalFrame frame({lat0, lon0, 0.0});
  runtime::ProtocolTiming timing;
  timing.resend_after = std::chrono::milliseconds(1);
  EnvClient client(bus, "tethys", "run-a", frame, timing);
  int ready = 0;
  client.OnReady([&] { ++ready; });
  const Grid& g = server.grid();
  const WaterVariables wv = WaterVariables::Find(g.variables());
  for (int k = 0; k < 200; ++k) {
    // A path east and down: about 7 cells.
    const Eigen::Vector3d p(3.0, 1.0 * k, 8.0 + 0.02 * k);
    const std::int64_t utime = 200'000 * k;
    LocalWater w;
    if (!client.Sample(p, utime, &w)) {
      Pump(bus, [&] { return client.Sample(p, utime, &w); }, [&] { client.Poll(WallClock::now()); });
    }
    const LocalWater direct = ToLocalWater(Interpolate(g, FromFlat(frame, p), DataTime_s(utime)), wv, 1025.0);
    ASSERT_EQ(world::Bits(w.temperature_degc), world::Bits(direct.temperature_degc)) << k;
    ASSERT_EQ(world::Bits(w.salinity_psu), world::Bits(direct.salinity_psu)) << k;
    ASSERT_EQ(world::Bits(w.chlorophyll_ugpl), world::Bits(direct.chlorophyll_ugpl)) << k;
    for (int i = 0; i < 3; ++i) ASSERT_EQ(world::Bits(w.current_ned_mps[i]), world::Bits(direct.current_ned_mps[i])) << k;
    ASSERT_FALSE(std::isnan(w.temperature_degc)) << k;  // the path stays in water
  }
  EXPECT_GE(client.stats().requests, 4);
  EXPECT_LE(client.stats().requests, 20);  // one per cell crossed, not one per sample
  EXPECT_EQ(client.stats().cells, client.stats().requests);
  EXPECT_EQ(ready, client.stats().cells);
  EXPECT_GE(client.stats().hits, 200 - client.stats().requests);
}

TEST(EnvClient, OutsideTheDataIsStillWaterWithNoScience) {
  runtime::Bus bus(Memq());
  EnvironmentNode server(bus, ScenarioWith("outside", test::kMontereyDir + "underwater_currents.csv"), "run-a");
  EnvClient client(bus, "tethys", "run-a", world::LocalFrame({0.0, 0.0, 0.0}));
  LocalWater w;
  const Eigen::Vector3d above(0, 0, -5.0);  // 5 m above the surface: outside the depth axis
  Pump(bus, [&] { return client.Sample(above, 0, &w); });
  EXPECT_TRUE(w.flags & kOutsideGrid);
  EXPECT_EQ(w.current_ned_mps, Eigen::Vector3d::Zero());
  EXPECT_EQ(w.density_kgpm3, 1025.0);
  EXPECT_TRUE(std::isnan(w.temperature_degc));
  // A little further out is still answered by the same (outside) cell.
  const auto before = client.stats().requests;
  EXPECT_TRUE(client.Sample({0, 0, -5.5}, 0, &w));
  EXPECT_EQ(client.stats().requests, before);
}

}  // namespace
}  // namespace shoal::environment
