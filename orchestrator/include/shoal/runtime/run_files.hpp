#pragma once
// Remote hosts need only Shoal installed (docs/MULTIHOST.md): a node the
// launcher starts on another host gets `--scenario-from-run` instead of
// `--scenario FILE` and asks the launcher for the scenario it resolved and
// the vehicle models it names (SHOAL_FILES_REQUEST -> SHOAL_FILES, pinned to
// the run id) before it builds anything. The files go to a private folder
// under $TMPDIR (or /tmp), removed when the process exits.
#include <shoal/run_files_t.hpp>

#include <string>

#include "shoal/runtime/node_main.hpp"
#include "shoal/runtime/scenario.hpp"

namespace shoal::runtime {

// The bundle of `s` for remote nodes: the scenario YAML with every vehicle's
// `model:` pointing into the bundle (models/<vehicle>.yaml) and the world's
// data paths made absolute (the data stays with the environment server).
// Throws ConfigError when a file cannot be read.
shoal::run_files_t MakeRunFiles(const Scenario& s, const std::string& run_id);

// --scenario FILE, or with --scenario-from-run the launcher's bundle (waits
// up to 10 s for it; std::runtime_error naming the cause otherwise).
Scenario LoadNodeScenario(const Args& a);

}  // namespace shoal::runtime
