// Open-loop tool: see openloop.hpp.
#include "shoal/vehicle/openloop.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>

#include "shoal/vehicle/model_loader.hpp"
#include "shoal/vehicle/vehicle_sim.hpp"
#include "shoal/world/csv.hpp"

namespace shoal::vehicle {
namespace {

enum class Col { kTime, kProp, kRudder, kElevator, kMass, kVbs, kDrop };

const std::map<std::string, Col>& Columns() {
  static const std::map<std::string, Col> cols{
      {"time_s", Col::kTime},           {"prop_omega_radps", Col::kProp}, {"rudder_rad", Col::kRudder},
      {"elevator_rad", Col::kElevator}, {"mass_position_m", Col::kMass},  {"vbs_volume_m3", Col::kVbs},
      {"drop_weight_released", Col::kDrop}};
  return cols;
}

using world::SplitCsvLine;
using world::TrimCsvField;

[[noreturn]] void Fail(const std::string& name, int line, const std::string& why) {
  throw CsvError(name + ":" + std::to_string(line) + ": " + why);
}

double ParseNumber(const std::string& cell, const std::string& col, const std::string& name, int line) {
  char* end = nullptr;
  const double v = std::strtod(cell.c_str(), &end);
  if (end == cell.c_str() || *end != '\0' || !std::isfinite(v)) {
    Fail(name, line, "column " + col + ": '" + cell + "' is not a finite number");
  }
  return v;
}

bool ParseBool(const std::string& cell, const std::string& col, const std::string& name, int line) {
  if (cell == "1" || cell == "true") return true;
  if (cell == "0" || cell == "false") return false;
  Fail(name, line, "column " + col + ": '" + cell + "' must be 0, 1, true or false");
}

}  // namespace

std::vector<CommandRow> ParseCommandsCsv(std::istream& in, const std::string& name, const VehicleParams& params) {
  std::vector<std::pair<std::string, Col>> header;
  std::vector<CommandRow> rows;
  CommandRow current{0.0, NeutralCommand(params)};
  std::string raw;
  int line = 0;
  while (std::getline(in, raw)) {
    ++line;
    const std::string text = TrimCsvField(raw);
    if (text.empty() || text[0] == '#') continue;
    const auto cells = SplitCsvLine(text);
    if (header.empty()) {
      bool has_time = false;
      for (const auto& c : cells) {
        const auto it = Columns().find(c);
        if (it == Columns().end()) Fail(name, line, "unknown column '" + c + "'");
        for (const auto& h : header) {
          if (h.first == c) Fail(name, line, "duplicate column '" + c + "'");
        }
        header.emplace_back(c, it->second);
        has_time = has_time || it->second == Col::kTime;
      }
      if (!has_time) Fail(name, line, "header must contain a time_s column");
      continue;
    }
    if (cells.size() != header.size()) {
      Fail(name, line, "expected " + std::to_string(header.size()) + " fields, got " + std::to_string(cells.size()));
    }
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const std::string& col = header[i].first;
      const std::string& cell = cells[i];
      if (cell.empty()) {
        if (header[i].second == Col::kTime) Fail(name, line, "column time_s: empty");
        continue;  // hold the previous value
      }
      ActuatorCommand& c = current.command;
      switch (header[i].second) {
        case Col::kTime: {
          const double t = ParseNumber(cell, col, name, line);
          if (t < 0.0) Fail(name, line, "column time_s: must be >= 0");
          if (!rows.empty() && t < rows.back().time_s) Fail(name, line, "column time_s: time goes backwards");
          current.time_s = t;
          break;
        }
        case Col::kProp: c.prop_omega_radps = ParseNumber(cell, col, name, line); break;
        case Col::kRudder: c.rudder_rad = ParseNumber(cell, col, name, line); break;
        case Col::kElevator: c.elevator_rad = ParseNumber(cell, col, name, line); break;
        case Col::kMass: c.mass_position_m = ParseNumber(cell, col, name, line); break;
        case Col::kVbs: c.vbs_volume_m3 = ParseNumber(cell, col, name, line); break;
        case Col::kDrop: c.drop_weight_released = ParseBool(cell, col, name, line); break;
      }
    }
    rows.push_back(current);
  }
  if (header.empty()) Fail(name, line, "no header row");
  return rows;
}

ActuatorCommand CommandAt(const std::vector<CommandRow>& rows, double time_s, const VehicleParams& params) {
  const auto it = std::upper_bound(rows.begin(), rows.end(), time_s,
                                   [](double t, const CommandRow& r) { return t < r.time_s; });
  if (it == rows.begin()) return NeutralCommand(params);
  return std::prev(it)->command;
}

namespace {

constexpr const char* kUsage =
    "usage: shoal-openloop --model MODEL.yaml --commands CMDS.csv --duration S --out TRAJ.csv\n"
    "                      [--dt S] [--current N,E,D] [--start-depth M] [--every S]\n"
    "  --model        vehicle model YAML (e.g. vehicle/models/tethys.yaml)\n"
    "  --commands     command schedule CSV; header names any subset of time_s, prop_omega_radps,\n"
    "                 rudder_rad, elevator_rad, mass_position_m, vbs_volume_m3, drop_weight_released;\n"
    "                 values hold between rows, missing columns stay neutral\n"
    "  --duration     simulated time, s, in (0, 1e7]\n"
    "  --dt           physics substep, s (default 0.02)\n"
    "  --current      uniform ocean current N,E,D in m/s (default 0,0,0)\n"
    "  --start-depth  initial depth, m (default 10), at rest in the water and level\n"
    "  --every        output interval, s (default: every substep); at most 2e6 rows\n"
    "  --out          trajectory CSV to write\n"
    "exit codes: 0 ok, 2 bad arguments/model/CSV, 3 cannot write the output\n";

constexpr double kMaxDurationS = 1e7;  // as a scenario's duration_s
constexpr double kMaxRows = 2e6;       // ~340 MB of trajectory CSV

struct Options {
  std::string model, commands, out;
  double duration_s{-1.0};
  double dt_s{0.02};
  double every_s{0.0};
  double start_depth_m{10.0};
  Eigen::Vector3d current_ned_mps{Eigen::Vector3d::Zero()};
};

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

double ArgNumber(const std::string& flag, const std::string& v) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (end == v.c_str() || *end != '\0' || !std::isfinite(x)) throw UsageError(flag + ": '" + v + "' is not a number");
  return x;
}

Options ParseArgs(int argc, char** argv, bool* help) {
  Options o;
  *help = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      *help = true;
      return o;
    }
    if (i + 1 >= argc) throw UsageError(a + ": missing value (or unknown flag)");
    const std::string v = argv[++i];
    if (a == "--model") o.model = v;
    else if (a == "--commands") o.commands = v;
    else if (a == "--out") o.out = v;
    else if (a == "--duration") o.duration_s = ArgNumber(a, v);
    else if (a == "--dt") o.dt_s = ArgNumber(a, v);
    else if (a == "--every") o.every_s = ArgNumber(a, v);
    else if (a == "--start-depth") o.start_depth_m = ArgNumber(a, v);
    else if (a == "--current") {
      std::stringstream ss(v);
      std::string part;
      int n = 0;
      while (std::getline(ss, part, ',')) {
        if (n >= 3) throw UsageError("--current: expected N,E,D");
        o.current_ned_mps[n++] = ArgNumber(a, part);
      }
      if (n != 3) throw UsageError("--current: expected N,E,D");
    } else {
      throw UsageError("unknown flag " + a);
    }
  }
  if (o.model.empty()) throw UsageError("--model is required");
  if (o.commands.empty()) throw UsageError("--commands is required");
  if (o.out.empty()) throw UsageError("--out is required");
  if (!(o.duration_s > 0.0 && o.duration_s <= kMaxDurationS)) {
    throw UsageError("--duration must be in (0, 1e7] s (a scenario's longest run, 116 days)");
  }
  if (!(o.dt_s > 0.0 && o.dt_s <= 0.1)) throw UsageError("--dt must be in (0, 0.1]");
  if (o.every_s < 0.0) throw UsageError("--every must be >= 0");
  // The trajectory is written as it goes; bound its size rather than fill the disk.
  const double rows = std::floor(o.duration_s / std::max(o.every_s, o.dt_s)) + 1.0;
  if (rows > kMaxRows) {
    std::ostringstream m;
    m << "--duration " << o.duration_s << " s at one row every " << std::max(o.every_s, o.dt_s) << " s would write "
      << rows << " rows (about " << rows * 170.0 / 1e9 << " GB); the limit is " << kMaxRows
      << " rows: raise --every or shorten --duration";
    throw UsageError(m.str());
  }
  return o;
}

void WriteRow(std::ostream& out, const TruthState& t) {
  const auto& p = t.p_ned_m;
  const auto& e = t.rpy_rad;
  const auto& v = t.v_body_mps;
  const auto& w = t.w_body_radps;
  out << static_cast<double>(t.utime) * 1e-6 << ',' << p.x() << ',' << p.y() << ',' << p.z() << ',' << e.x() << ','
      << e.y() << ',' << e.z() << ',' << v.x() << ',' << v.y() << ',' << v.z() << ',' << w.x() << ',' << w.y() << ','
      << w.z() << ',' << t.speed_mps() << '\n';
}

}  // namespace

int OpenLoopMain(int argc, char** argv) {
  bool help = false;
  Options o;
  try {
    o = ParseArgs(argc, argv, &help);
  } catch (const UsageError& e) {
    std::cerr << "shoal-openloop: " << e.what() << "\n" << kUsage;
    return 2;
  }
  if (help) {
    std::cout << kUsage;
    return 0;
  }
  VehicleParams params;
  std::vector<CommandRow> rows;
  try {
    params = LoadVehicleModel(o.model);
    std::ifstream in(o.commands);
    if (!in) throw CsvError(o.commands + ":0: cannot open");
    rows = ParseCommandsCsv(in, o.commands, params);
  } catch (const std::exception& e) {
    std::cerr << "shoal-openloop: " << e.what() << "\n";
    return 2;
  }
  std::ofstream out(o.out);
  if (!out) {
    std::cerr << "shoal-openloop: cannot write " << o.out << "\n";
    return 3;
  }
  out << std::setprecision(10);
  out << "time_s,north_m,east_m,depth_m,roll_rad,pitch_rad,yaw_rad,u_mps,v_mps,w_mps,p_radps,q_radps,r_radps,speed_mps\n";

  InitialState init;
  init.p_ned_m.z() = o.start_depth_m;
  VehicleSim sim(params, init);
  WaterSample water;
  water.current_ned_mps = o.current_ned_mps;
  water.density_kgpm3 = params.fluid_density_kgpm3;
  const auto dt_us = static_cast<std::int64_t>(std::llround(o.dt_s * 1e6));
  const auto end_us = static_cast<std::int64_t>(std::llround(o.duration_s * 1e6));
  const auto every_us = static_cast<std::int64_t>(std::llround(o.every_s * 1e6));
  std::int64_t next_out_us = 0;
  auto maybe_write = [&] {
    if (sim.utime() >= next_out_us) {
      WriteRow(out, sim.truth());
      next_out_us = every_us > 0 ? (sim.utime() / every_us + 1) * every_us : sim.utime() + 1;
    }
  };
  sim.StartInWater(water.current_ned_mps);  // at rest in the water: drifting with it from t = 0
  maybe_write();
  while (sim.utime() < end_us) {
    const double t_s = static_cast<double>(sim.utime()) * 1e-6;
    sim.Step(CommandAt(rows, t_s, params), water, static_cast<double>(std::min(dt_us, end_us - sim.utime())) * 1e-6);
    maybe_write();
  }
  out.flush();
  if (!out) {
    std::cerr << "shoal-openloop: write failed on " << o.out << "\n";
    return 3;
  }
  return 0;
}

}  // namespace shoal::vehicle
