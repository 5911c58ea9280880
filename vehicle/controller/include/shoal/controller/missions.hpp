#pragma once
// Missions: one small state machine each, built from behaviours.hpp.
//
//   yoyo        YOYO -> (duration_s) SURFACING -> SURFACED
//   hold_depth  HOLD_DEPTH -> (duration_s) SURFACING -> SURFACED
//   drift       DRIFT -> (duration_s) SURFACING -> SURFACED
//   waypoints   WAYPOINT index=i ... -> SURFACING -> SURFACED (a leg timeout skips to the next leg)
//   hotbunk_sv  STATION -> (RELIEVE received, ACK sent) SURFACING -> SURFACED; answers every
//               later RELIEVE with another ACK (the RV retries when an ACK is lost)
//   hotbunk_rv  MIDCOURSE [GPS_SURFACING] -> TERMINAL_HOMING -> HANDSHAKE -> DONE [-> SURFACING]
//               recoveries: no valid DAT fix for dat_loss_timeout_s -> SURFACE_FOR_FIX ->
//               MIDCOURSE (retry; after max_homing_retries -> ABORTED); no ACK within
//               ack_timeout_s -> resend (handshake_retries times) -> ABORTED; midcourse_timeout_s,
//               homing_timeout_s -> ABORTED. ABORTED surfaces and stays there.
//
// Events (Output::events, one string each, space-separated key=value pairs;
// the first pair is always phase=... or event=...):
//   phase=<PHASE> [details]               every phase change
//   event=SURFACED depth_m=..             reached the surface
//   event=GPS_FIX lat_deg=.. lon_deg=.. dr_error_m=..  first GPS fix of a surfacing
//   event=SURFACE_TIMEOUT drop_weight=0|1 not at the surface after surface_timeout_s
//   event=MISSION_TIMEOUT elapsed_s=..    duration_s reached
//   event=MISSION_COMPLETE
//   event=WAYPOINT_REACHED index=.. / event=WAYPOINT_TIMEOUT index=..
//   event=FIRST_DAT_FIX range_m=.. azimuth_deg=..
//   event=SLOW_DOWN range_m=..            inside r1
//   event=DAT_LOST since_s=.. retry=..    no valid fix for dat_loss_timeout_s
//   event=RELIEVE_SENT to=.. attempt=..
//   event=HANDSHAKE_TIMEOUT attempt=n retry=n   (no ACK for attempt n; RELIEVE re-sent as attempt n+1)
//   event=HANDSHAKE_TIMEOUT attempt=n final=1   (the last attempt timed out; ABORT follows)
//   event=ACK_RECEIVED from=.. attempt=.. / event=RELIEVE_RECEIVED from=.. / event=ACK_SENT to=..
//   event=ABORT reason=midcourse_timeout|homing_timeout|dat_lost|handshake_failed|surface_timeout
#include <memory>
#include <string>
#include <vector>

#include "shoal/controller/behaviours.hpp"
#include "shoal/controller/config.hpp"
#include "shoal/controller/navigation.hpp"
#include "shoal/controller/types.hpp"

namespace shoal::controller {

struct MissionContext {
  const ControllerConfig& cfg;
  const Input& in;
  const NavEstimate& nav;
  const DeadReckoning& dr;  // for lat/lon -> local NED
  double t_s{0.0};          // sim time, s (from Input::utime)
};

struct MissionStep {
  Setpoint sp;
  std::vector<ModemMessage> tx;
  std::int32_t dat_ping_target{-1};
  std::vector<std::string> events;
};

class Mission {
 public:
  virtual ~Mission() = default;
  virtual void Step(const MissionContext& c, MissionStep* out) = 0;
  virtual std::string phase() const = 0;
};

// Throws std::invalid_argument for MissionKind::kExternal (no built-in controller).
std::unique_ptr<Mission> MakeMission(const ControllerConfig& cfg);

}  // namespace shoal::controller
