#include "shoal/environment/cli.hpp"

#include <iostream>

#include "shoal/environment/binary_format.hpp"
#include "shoal/environment/loaders.hpp"

namespace shoal::environment {
namespace {

void PrintUsage(const std::vector<Subcommand>& subcommands, std::ostream& os) {
  os << "usage: shoal-environment <subcommand> [args]\n\n"
        "Ocean data for Shoal: LRAUV CSV, CF NetCDF or Shoal binary (.bin, memory-mapped).\n\n"
        "subcommands:\n";
  for (const Subcommand& s : subcommands) os << "  " << s.usage << "\n      " << s.summary << "\n";
  os << "  --help\n      this text\n";
}

int Convert(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  if (args.size() != 2) {
    err << "shoal-environment convert: expected IN OUT, got " << args.size() << " arguments\n";
    return 2;
  }
  ConvertToBinary(args[0], args[1]);
  const Grid g = MapBinary(args[1]);
  out << "wrote " << args[1] << ": " << g.time_s().size() << " times x " << g.depth_m().size() << " depths x "
      << g.lat_deg().size() << " lats x " << g.lon_deg().size() << " lons, " << g.num_variables()
      << " variables\n";
  return 0;
}

int Info(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  if (args.size() != 1) {
    err << "shoal-environment info: expected FILE\n";
    return 2;
  }
  const Grid g = LoadOceanData(args[0]);
  const char* names[4] = {"time_s", "depth_m", "lat_deg", "lon_deg"};
  for (int a = 0; a < 4; ++a) {
    const Axis& ax = g.axis(static_cast<Grid::AxisId>(a));
    out << names[a] << ": " << ax.size() << " values, " << ax.front() << " .. " << ax.back() << "\n";
  }
  for (const VariableInfo& v : g.variables()) {
    out << "variable " << v.name << " (" << (v.standard_name.empty() ? "-" : v.standard_name) << ", "
        << (v.units.empty() ? "-" : v.units) << ")\n";
  }
  return 0;
}

}  // namespace

std::vector<Subcommand> CoreSubcommands() {
  return {
      {"convert", "convert IN OUT", "convert an LRAUV CSV or CF NetCDF file to the memory-mapped binary format",
       Convert, ""},
      {"info", "info FILE", "print the axes and variables of an ocean-data file", Info, ""},
  };
}

int RunSubcommands(const std::vector<Subcommand>& subcommands, int argc, char** argv, std::ostream& out,
                   std::ostream& err) {
  if (argc < 2) {
    PrintUsage(subcommands, err);
    return 2;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    PrintUsage(subcommands, out);
    return 0;
  }
  for (const Subcommand& s : subcommands) {
    if (s.name != name) continue;
    const std::vector<std::string> args(argv + 2, argv + argc);
    for (const std::string& a : args) {
      if (a == "--help" || a == "-h") {
        if (!s.help.empty()) {
          out << s.help;
        } else {
          out << "usage: shoal-environment " << s.usage << "\n  " << s.summary << "\n";
        }
        return 0;
      }
    }
    try {
      return s.run(args, out, err);
    } catch (const std::exception& e) {
      err << "shoal-environment " << name << ": " << e.what() << "\n";
      return 1;
    }
  }
  err << "shoal-environment: unknown subcommand '" << name << "'\n";
  PrintUsage(subcommands, err);
  return 2;
}

int EnvironmentMain(int argc, char** argv) {
  return RunSubcommands(CoreSubcommands(), argc, argv, std::cout, std::cerr);
}

}  // namespace shoal::environment
