#pragma once
#include <vector>

#include "shoal/launcher/nodes.hpp"

namespace shoal::launcher {

std::vector<NodeSpec> VehicleNodeSpecs(const runtime::Scenario& s, const RunContext& ctx);
std::vector<NodeSpec> EnvironmentNodeSpecs(const runtime::Scenario& s, const RunContext& ctx);
std::vector<NodeSpec> AcousticsNodeSpecs(const runtime::Scenario& s, const RunContext& ctx);
std::vector<NodeSpec> ControllerNodeSpecs(const runtime::Scenario& s, const RunContext& ctx);
void ValidateVehicles(const runtime::Scenario& s);

}  // namespace shoal::launcher
