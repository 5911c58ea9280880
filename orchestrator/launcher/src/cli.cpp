#include "shoal/launcher/cli.hpp"

#include <cstdio>

namespace shoal::launcher {

std::vector<std::pair<std::string, CommandMain>>& ExtraCommands() {
  static std::vector<std::pair<std::string, CommandMain>> c;
  return c;
}

void PrintRunReport(std::ostream& out, const RunResult& r) {
  char line[256];
  std::snprintf(line, sizeof line, "shoal: %s  sim %.1f s  wall %.2f s  RTF %.0f  windows %lld\n", r.status.c_str(),
                r.sim_s, r.wall_s, r.rtf, r.windows);
  out << r.report_text;
  for (const auto& a : r.assertions) {
    out << (a.passed ? "  PASS  " : "  FAIL  ") << a.name << (a.detail.empty() ? "" : ": " + a.detail) << "\n";
  }
  out << line;
  if (!r.abort_reason.empty() && r.abort_reason != "complete") out << "shoal: " << r.abort_reason << "\n";
  out << "shoal: run directory " << r.out_dir << " (summary.json, log.lcm)\n";
}

}  // namespace shoal::launcher
