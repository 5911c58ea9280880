#pragma once
// A Monte Carlo campaign (docs/SWEEP.md): a base scenario, the parameters
// to vary by path into it (each a list, a grid or seeded random draws), the
// seeds per cell, the metrics to tabulate. The cells are the Cartesian
// product of the parameters' values (the first parameter varies slowest);
// every cell runs `seeds` missions with seeds first_seed, first_seed + 1, ...
// (the same seeds in every cell: common random numbers, so two cells differ
// by their parameters, not by their luck).
//
// Run i (0-based) is cell i / seeds with seed index i % seeds; its name is
// c<cell>-s<seed index> (zero-padded). A shard i/N takes the runs whose
// index is i mod N.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "shoal/runtime/scenario.hpp"

namespace shoal::sweep {

struct Parameter {
  std::string path;                 // into the scenario (scenario_path.hpp)
  std::string name;                 // column name (default: the path)
  std::vector<std::string> values;  // as YAML scalars, in order
  bool numeric{true};               // every value a number (figures plot it on a numeric axis)
};

// A figure per run for results.csv, read from its summary.json.
struct Metric {
  std::string name;
  std::string kind;     // "event": sim time of the first timeline event of `vehicle` containing `match`;
                        // "summary": the number at `path` in summary.json
  std::string vehicle, match;
  std::string path;     // e.g. vehicles.rv.energy_used_wh, vehicles.rv.p_ned_m[0]
};

// What aggregating a campaign's results needs; written to DIR/campaign.json
// and read back, so `shoal sweep collect` needs nothing but the directories.
struct Plan {
  std::string name;
  std::string id;                   // FNV-1a-64 (hex) of what the runs depend on
  std::string campaign_file;
  std::string scenario_file;
  int seeds{1};
  std::uint64_t first_seed{1};
  std::vector<Parameter> parameters;
  std::vector<std::string> assertions;  // the base scenario's assertion names, in order
  std::vector<std::string> success;     // the assertions a success needs (default: all of them)
  std::vector<Metric> metrics;
  int cells() const;
  int runs() const { return cells() * seeds; }
  // The value index of each parameter in `cell`.
  std::vector<int> CellValues(int cell) const;
  std::string RunName(int index) const;
  std::uint64_t SeedOf(int index) const { return first_seed + static_cast<std::uint64_t>(index % seeds); }
};

struct Campaign {
  Plan plan;
  std::string description;
  bool distributed{false};          // mode: distributed (default embedded)
  bool keep_logs{false};            // keep every run's log.lcm (default: deleted once summarised)
  YAML::Node base;                  // the base scenario, with the fixed `set:` values applied
};

// The scenario's own validation (the launcher's section validators).
using ScenarioValidator = std::function<void(const runtime::Scenario&)>;

// Loads and checks a campaign: the file's keys, the base scenario, and
// every parameter value (each in the first cell with the others at their
// first value) against `validate`. Throws runtime::ConfigError naming the
// campaign file, line and key.
Campaign LoadCampaign(const std::string& file, const ScenarioValidator& validate);

// The scenario of one run: the base with the cell's values and the seed.
YAML::Node RunScenarioYaml(const Campaign& c, int index);
// The same, parsed (relative paths resolve beside the base scenario).
runtime::Scenario RunScenario(const Campaign& c, int index);

// JSON arrays: of strings; of the parameters ({name, path, numeric, values}).
std::string StringsJson(const std::vector<std::string>& list);
std::string ParametersJson(const std::vector<Parameter>& params);

// DIR/campaign.json and back; ReadPlan throws runtime::ConfigError naming the file.
std::string PlanJson(const Plan& p);
Plan ReadPlan(const std::string& file);

// "i/N" with 0 <= i < N; throws std::invalid_argument naming --shard.
std::pair<int, int> ParseShard(const std::string& text);

}  // namespace shoal::sweep
