#pragma once
#include <string>

#include "shoal/orchestrator/orchestrator.hpp"

namespace shoal::orchestrator {

// The orchestrator's statistics as a JSON object: status, sim/wall time,
// windows, and per participant: windows, grant resends, duplicate DONEs,
// resends requested, duplicates dropped, DONE repeats, a hash over its
// state after every window.
std::string OrchestratorJson(const Orchestrator& o);

}  // namespace shoal::orchestrator
