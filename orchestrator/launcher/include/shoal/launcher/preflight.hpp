#pragma once
// The preflight of a run across hosts (docs/MULTIHOST.md, "Preflight"):
// before any node starts, the launcher starts `shoal probe` on every remote
// host through that host's remote-shell template, and the two sides ping
// each other on the run's group and port block (channel SHOAL_PROBE, a
// heartbeat_t pinned to the run id). A host passes when each side has heard
// the other; otherwise the run stops with exit 3 naming the host and the
// likely cause (no route, TTL, IGMP snooping, a firewall, Shoal missing),
// within seconds rather than after a join timeout.
#include <string>
#include <vector>

#include "shoal/launcher/nodes.hpp"
#include "shoal/runtime/node_main.hpp"
#include "shoal/runtime/scenario.hpp"

namespace shoal::launcher {

// "" when every host passed, else one paragraph per failed host.
// `need`: the node executables each host must have in its bin dir.
std::string PreflightHosts(const runtime::Scenario& s, const RunContext& ctx, const std::vector<NodeSpec>& specs,
                           double timeout_s);

// `shoal probe`: the remote side (exit 0 both ways heard, 3 otherwise).
int ProbeMain(int argc, char** argv);

}  // namespace shoal::launcher
