#include "shoal/environment/served_world.hpp"

namespace shoal::environment {

ServedWorld::ServedWorld(runtime::Bus& bus, const runtime::Scenario& s, const std::string& run_id,
                         runtime::ProtocolTiming timing) {
  if (!s.world.ocean_data.empty()) {
    env_ = std::make_unique<EnvironmentNode>(bus, s, run_id, timing);
  } else {
    bare_ = std::make_unique<runtime::Participant>(bus, "environment", "environment", run_id, timing);
    bare_->OnWindow([this](const runtime::Window&) { bare_->Finish(-1, 0); });
  }
  if (s.world.tiles_from_server) tiles_ = std::make_unique<tiles::TileServer>(bus, s.Resolve(s.world.bathymetry), run_id);
}

void ServedWorld::Poll(runtime::WallClock::time_point now) {
  if (env_) env_->Poll(now);
  if (bare_) bare_->Poll(now);
  if (tiles_) tiles_->Poll(now);
}

bool ServedWorld::ended() const { return env_ ? env_->ended() : bare_->ended(); }

}  // namespace shoal::environment
