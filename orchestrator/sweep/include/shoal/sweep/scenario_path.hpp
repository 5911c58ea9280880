#pragma once
// Paths into a scenario's YAML tree, as a campaign names its parameters
// (docs/SWEEP.md, "Parameters"):
//
//   acoustics.excess_loss_db                 a key of a mapping
//   vehicles[rv].controller.dat_ping_period_s  a list item by its `name:`
//   faults[0].at_s, world.current_ned_mps[1]   a list item by its index
//
// Setting a value creates the mappings missing along the path (a scenario
// that omits `acoustics.noise` takes `acoustics.noise.wind_speed_mps`), but
// never a list item, and never turns a scalar into a mapping. Whether the
// last key is one the scenario knows, and whether the value has the right
// type and range, is the scenario's own validation's call (the loaders
// reject unknown keys), so a campaign accepts exactly what a scenario file
// would.
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace shoal::sweep {

class PathError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct PathStep {
  std::string key;                        // a mapping key ("" = the step selects from a list only)
  std::vector<std::string> selectors;     // [rv], [0]: after the key, in order
};

// Throws PathError naming the character and the reason.
std::vector<PathStep> ParsePath(const std::string& path);

// Sets the node at `path` in `root` (modified in place) to `value`.
// Throws PathError naming the part of the path that does not resolve.
void SetByPath(YAML::Node root, const std::string& path, const YAML::Node& value);

}  // namespace shoal::sweep
