#pragma once
// Everything the environment server process serves for one run: ocean data
// cells (EnvironmentNode, when world.ocean_data is set) and bathymetry tiles
// (TileServer, when world.tiles_from_server is set). It takes part in the
// time protocol as "environment" either way, so it is up before the first
// grant and a dead server is named by the orchestrator.
#include <memory>

#include "shoal/environment/environment_node.hpp"
#include "shoal/runtime/participant.hpp"
#include "shoal/runtime/scenario.hpp"
#include "shoal/tiles/tile_server.hpp"

namespace shoal::environment {

class ServedWorld {
 public:
  ServedWorld(runtime::Bus& bus, const runtime::Scenario& s, const std::string& run_id,
              runtime::ProtocolTiming timing = {});
  static bool Needed(const runtime::Scenario& s) { return !s.world.ocean_data.empty() || s.world.tiles_from_server; }

  void Poll(runtime::WallClock::time_point now);
  bool ended() const;
  const EnvironmentNode* ocean() const { return env_.get(); }

 private:
  std::unique_ptr<EnvironmentNode> env_;
  std::unique_ptr<runtime::Participant> bare_;  // tiles only: a participant that finishes every window at once
  std::unique_ptr<tiles::TileServer> tiles_;
};

}  // namespace shoal::environment
