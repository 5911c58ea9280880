#pragma once
// Shared by the sweep integration tests.
#include <sstream>
#include <string>

namespace shoal::testing {

// results.csv without its wall-clock columns (the last two: wall_s, rtf).
inline std::string WithoutWallClock(const std::string& csv) {
  std::istringstream in(csv);
  std::string line, out;
  while (std::getline(in, line)) {
    for (int k = 0; k < 2; ++k) line = line.substr(0, line.rfind(','));
    out += line + "\n";
  }
  return out;
}

}  // namespace shoal::testing
