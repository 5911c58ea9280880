#pragma once
// The controller core: Input (a STATE) -> Output (its COMMAND). Pure: no LCM,
// no clock, no files. Sim time is Input::utime and nothing else.
//
// Retransmissions: a STATE whose utime was already answered gets the cached
// Output for that stamp, bit-identical, and changes nothing (navigation,
// mission and loops advance once per stamp). A STATE older than the newest
// answered one and no longer cached cannot be answered without rewinding
// and gets nullopt (the node then stays silent; the vehicle re-requests).
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "shoal/controller/config.hpp"
#include "shoal/controller/loops.hpp"
#include "shoal/controller/missions.hpp"
#include "shoal/controller/navigation.hpp"
#include "shoal/controller/types.hpp"
#include "shoal/world/recent.hpp"

namespace shoal::controller {

class ControllerCore {
 public:
  // Throws std::invalid_argument when config.mission is kExternal.
  ControllerCore(ControllerConfig config, const world::Geodetic& origin);

  std::optional<Output> Step(const Input& in);

  const ControllerConfig& config() const { return config_; }
  const NavEstimate& nav() const { return dr_.estimate(); }
  std::string phase() const { return mission_->phase(); }
  std::int64_t steps() const { return steps_; }                  // distinct stamps computed
  std::int64_t retransmissions() const { return retransmissions_; }  // answered from the cache
  static constexpr std::size_t kCacheDepth = 64;

 private:
  ControllerConfig config_;
  DeadReckoning dr_;
  std::unique_ptr<Mission> mission_;
  LoopState loops_;
  world::Recent<Output> cache_{kCacheDepth};  // by window start
  std::int64_t last_utime_{0};
  bool started_{false};
  std::int64_t steps_{0};
  std::int64_t retransmissions_{0};
};

}  // namespace shoal::controller
