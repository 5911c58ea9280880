#include "shoal/controller/missions.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace shoal::controller {
namespace {

std::string F(double v, int decimals = 1) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

// The phases of every mission, and their names in the controller's events
// (phase=<NAME>, docs/CONTROLLER.md): one table.
enum class Phase {
  kStart, kYoyo, kHoldDepth, kDrift, kWaypoint, kStation, kMidcourse, kGpsSurfacing, kTerminalHoming, kSurfaceForFix,
  kHandshake, kDone, kSurfacing, kSurfaced, kAborted
};
struct PhaseRow {
  Phase phase;
  const char* name;
};
constexpr PhaseRow kPhases[] = {
    {Phase::kStart, "START"},
    {Phase::kYoyo, "YOYO"},
    {Phase::kHoldDepth, "HOLD_DEPTH"},
    {Phase::kDrift, "DRIFT"},
    {Phase::kWaypoint, "WAYPOINT"},
    {Phase::kStation, "STATION"},
    {Phase::kMidcourse, "MIDCOURSE"},
    {Phase::kGpsSurfacing, "GPS_SURFACING"},
    {Phase::kTerminalHoming, "TERMINAL_HOMING"},
    {Phase::kSurfaceForFix, "SURFACE_FOR_FIX"},
    {Phase::kHandshake, "HANDSHAKE"},
    {Phase::kDone, "DONE"},
    {Phase::kSurfacing, "SURFACING"},
    {Phase::kSurfaced, "SURFACED"},
    {Phase::kAborted, "ABORTED"},
};

std::string PhaseName(Phase p) {
  for (const auto& r : kPhases) {
    if (r.phase == p) return r.name;
  }
  return "UNKNOWN";
}

// Shared by every mission: phase bookkeeping, message ids, the final
// surfacing (SURFACING -> SURFACED, prop off and floating afterwards).
class MissionBase : public Mission {
 public:
  std::string phase() const override { return PhaseName(phase_); }

 protected:
  void SetPhase(Phase p, double t_s, MissionStep* out, const std::string& details = "") {
    phase_ = p;
    phase_start_s_ = t_s;
    out->events.push_back("phase=" + PhaseName(p) + (details.empty() ? "" : " " + details));
  }
  double InPhase(double t_s) const { return t_s - phase_start_s_; }

  ModemMessage Message(std::int32_t dst, std::string payload) {
    ModemMessage m;
    m.dst_address = dst;
    m.message_id = ++next_message_id_;
    m.payload = PayloadBytes(payload);
    return m;
  }

  void StartSurfacing(Phase p, double t_s, MissionStep* out, const std::string& details = "") {
    SetPhase(p, t_s, out, details);
    surface_.Start(t_s);
    surface_reported_ = false;
    gps_reported_ = false;
  }
  // Runs the surface behaviour and reports SURFACED / GPS_FIX / SURFACE_TIMEOUT once each.
  Status SurfaceStep(const MissionContext& c, MissionStep* out) {
    const Status s = surface_.Step(c.cfg, c.t_s, c.nav, c.in, &out->sp);
    if (surface_.at_surface() && !surface_reported_) {
      surface_reported_ = true;
      out->events.push_back("event=SURFACED depth_m=" + F(c.nav.depth_m, 2));
    }
    if (surface_.got_gps() && !gps_reported_) {
      gps_reported_ = true;
      out->events.push_back("event=GPS_FIX lat_deg=" + F(c.in.gps_lat_deg, 7) + " lon_deg=" + F(c.in.gps_lon_deg, 7) +
                            " dr_error_m=" + F(c.nav.gps_correction_m, 1));
    }
    if (s == Status::kTimedOut && !surface_timeout_reported_) {
      surface_timeout_reported_ = true;
      out->events.push_back(std::string("event=SURFACE_TIMEOUT drop_weight=") +
                            (c.cfg.drop_weight_on_surface_timeout ? "1" : "0"));
    }
    return s;
  }
  // The final phase: surface and stay there.
  void FinalSurfaceStep(const MissionContext& c, MissionStep* out) {
    const Status s = SurfaceStep(c, out);
    if (s == Status::kDone && phase_ != Phase::kSurfaced) SetPhase(Phase::kSurfaced, c.t_s, out);
  }
  Phase phase_{Phase::kStart};
  double phase_start_s_{0.0};
  SurfaceBehaviour surface_;
  bool surface_reported_{false}, gps_reported_{false}, surface_timeout_reported_{false};
  std::int64_t next_message_id_{0};
};

bool MissionOver(const MissionContext& c, double start_s) {
  return c.cfg.duration_s > 0.0 && c.t_s - start_s >= c.cfg.duration_s;
}

// ---------------------------------------------------------------- simple missions

// yoyo, hold_depth, drift: one activity until duration_s, then surface.
class TimedMission : public MissionBase {
 public:
  explicit TimedMission(MissionKind k) : kind_(k) {}
  void Step(const MissionContext& c, MissionStep* out) override {
    if (phase_ == Phase::kStart) {
      start_s_ = c.t_s;
      hold_heading_rad_ = std::isfinite(c.cfg.heading_rad) ? c.cfg.heading_rad : c.nav.yaw_rad;
      SetPhase(ActivityPhase(), c.t_s, out, Details(c));
    }
    if (phase_ == ActivityPhase() && MissionOver(c, start_s_)) {
      out->events.push_back("event=MISSION_TIMEOUT elapsed_s=" + F(c.t_s - start_s_));
      StartSurfacing(Phase::kSurfacing, c.t_s, out);
    }
    if (phase_ == ActivityPhase()) {
      out->sp = Activity(c);
    } else {
      FinalSurfaceStep(c, out);
    }
  }

 private:
  Phase ActivityPhase() const {
    return kind_ == MissionKind::kYoyo ? Phase::kYoyo : kind_ == MissionKind::kHoldDepth ? Phase::kHoldDepth
                                                                                         : Phase::kDrift;
  }
  std::string Details(const MissionContext& c) const {
    if (kind_ == MissionKind::kYoyo) {
      return "min_depth_m=" + F(c.cfg.yoyo_min_depth_m) + " max_depth_m=" + F(c.cfg.yoyo_max_depth_m) +
             " rudder_deg=" + F(c.cfg.yoyo_rudder_rad / kDegToRad);
    }
    std::string d = "depth_m=" + F(c.cfg.depth_m);
    if (kind_ == MissionKind::kHoldDepth) d += " heading_deg=" + F(hold_heading_rad_ / kDegToRad);
    return d;
  }
  Setpoint Activity(const MissionContext& c) {
    if (kind_ == MissionKind::kYoyo) return yoyo_.Step(c.cfg, c.nav, c.cfg.speed_mps);
    if (kind_ == MissionKind::kDrift) return DriftSetpoint(c.cfg.depth_m);
    Setpoint sp;
    sp.speed_mps = c.cfg.speed_mps;
    sp.heading_rad = hold_heading_rad_;
    sp.depth_m = c.cfg.depth_m;
    return sp;
  }

  MissionKind kind_;
  double start_s_{0.0};
  double hold_heading_rad_{0.0};
  YoyoBehaviour yoyo_;
};

class WaypointsMission : public MissionBase {
 public:
  void Step(const MissionContext& c, MissionStep* out) override {
    if (phase_ == Phase::kStart) StartLeg(0, c, out);
    if (phase_ == Phase::kWaypoint) {
      const Waypoint& w = c.cfg.waypoints[leg_];
      const double depth = FollowTerrain(c, std::isfinite(w.depth_m) ? w.depth_m : c.cfg.depth_m, out);
      const Status s = GotoStep(c.dr.ToNe(w.lat_deg, w.lon_deg), depth, c.cfg.speed_mps, c.cfg.waypoint_radius_m,
                                c.nav, &out->sp);
      if (s == Status::kDone) {
        out->events.push_back("event=WAYPOINT_REACHED index=" + std::to_string(leg_));
        StartLeg(leg_ + 1, c, out);
      } else if (InPhase(c.t_s) >= c.cfg.leg_timeout_s) {
        out->events.push_back("event=WAYPOINT_TIMEOUT index=" + std::to_string(leg_));
        StartLeg(leg_ + 1, c, out);
      }
    }
    if (phase_ != Phase::kWaypoint) FinalSurfaceStep(c, out);
  }

 private:
  void StartLeg(std::size_t i, const MissionContext& c, MissionStep* out) {
    leg_ = i;
    if (i >= c.cfg.waypoints.size()) {
      out->events.push_back("event=MISSION_COMPLETE");
      StartSurfacing(Phase::kSurfacing, c.t_s, out);
      return;
    }
    const Waypoint& w = c.cfg.waypoints[i];
    SetPhase(Phase::kWaypoint, c.t_s, out,
             "index=" + std::to_string(i) + " lat_deg=" + F(w.lat_deg, 6) + " lon_deg=" + F(w.lon_deg, 6));
  }
  // The leg's depth, or with altitude_m set and the DVL locked, the depth that
  // puts the vehicle altitude_m above the seabed it measures (reported once
  // per change of lock as TERRAIN_LOCK / TERRAIN_LOST).
  double FollowTerrain(const MissionContext& c, double leg_depth_m, MissionStep* out) {
    if (!std::isfinite(c.cfg.altitude_m)) return leg_depth_m;
    const bool lock = c.in.dvl_bottom_lock && std::isfinite(c.in.altitude_m);
    if (lock != following_) {
      following_ = lock;
      out->events.push_back(lock ? "event=TERRAIN_LOCK altitude_m=" + F(c.in.altitude_m)
                                 : "event=TERRAIN_LOST depth_m=" + F(c.nav.depth_m));
    }
    if (!lock) return leg_depth_m;
    return std::clamp(c.nav.depth_m + c.in.altitude_m - c.cfg.altitude_m, c.cfg.follow_min_depth_m,
                      c.cfg.follow_max_depth_m);
  }
  std::size_t leg_{0};
  bool following_{false};
};

// ---------------------------------------------------------------- hot-bunking, sampling vehicle

class HotbunkSvMission : public MissionBase {
 public:
  void Step(const MissionContext& c, MissionStep* out) override {
    if (phase_ == Phase::kStart) {
      start_s_ = c.t_s;
      SetPhase(Phase::kStation, c.t_s, out,
               std::string("mode=") + (c.cfg.station_mode == StationMode::kDrift ? "drift" : "circle") +
                   " depth_m=" + F(c.cfg.depth_m));
    }
    for (const ModemMessage& m : c.in.rx) {
      if (m.dst_address != -1 && m.dst_address != c.in.modem_address) continue;
      const auto rv = ParsePayload(PayloadText(m), "RELIEVE");
      if (!rv) continue;
      if (c.cfg.partner_address >= 0 && m.src_address != c.cfg.partner_address) continue;
      out->events.push_back("event=RELIEVE_RECEIVED from=" + std::to_string(m.src_address) +
                            " range_m=" + F(m.range_m));
      out->tx.push_back(Message(m.src_address, AckPayload(c.in.modem_address)));
      ++acks_sent_;
      out->events.push_back("event=ACK_SENT to=" + std::to_string(m.src_address) +
                            " count=" + std::to_string(acks_sent_));
      if (phase_ == Phase::kStation) StartSurfacing(Phase::kSurfacing, c.t_s, out, "reason=relieved");
    }
    if (phase_ == Phase::kStation && MissionOver(c, start_s_)) {
      out->events.push_back("event=MISSION_TIMEOUT elapsed_s=" + F(c.t_s - start_s_));
      StartSurfacing(Phase::kSurfacing, c.t_s, out, "reason=timeout");
    }
    if (phase_ == Phase::kStation) {
      if (c.cfg.station_mode == StationMode::kDrift) {
        out->sp = DriftSetpoint(c.cfg.depth_m);
      } else {
        out->sp.speed_mps = c.cfg.speed_mps;
        out->sp.steer = SteerMode::kRudder;
        out->sp.rudder_rad = c.cfg.yoyo_rudder_rad;
        out->sp.vertical = VerticalMode::kDepth;
        out->sp.depth_m = c.cfg.depth_m;
      }
    } else {
      FinalSurfaceStep(c, out);
    }
  }

 private:
  double start_s_{0.0};
  int acks_sent_{0};
};

// ---------------------------------------------------------------- hot-bunking, relief vehicle

class HotbunkRvMission : public MissionBase {
 public:
  void Step(const MissionContext& c, MissionStep* out) override {
    const ControllerConfig& cfg = c.cfg;
    if (phase_ == Phase::kStart) EnterMidcourse(c, out);
    ReadDat(c, out);
    const bool acked = ReadAck(c);

    if (phase_ == Phase::kMidcourse || phase_ == Phase::kGpsSurfacing) {
      if (c.t_s - midcourse_start_s_ >= cfg.midcourse_timeout_s) return Abort("midcourse_timeout", c, out);
    }
    if (phase_ == Phase::kMidcourse) {
      const Eigen::Vector2d wp = c.dr.ToNe(cfg.rendezvous.lat_deg, cfg.rendezvous.lon_deg);
      const Status s = GotoStep(wp, TransitDepth(cfg), cfg.speed_mps, cfg.waypoint_radius_m, c.nav, &out->sp);
      const double since_gps_s = c.nav.last_gps_utime < 0 ? c.t_s - midcourse_start_s_
                                                           : c.t_s - static_cast<double>(c.nav.last_gps_utime) * 1e-6;
      if (s == Status::kDone) {
        EnterHoming(c, out, "waypoint_dist_m=" + F((wp - c.nav.p_ne_m).norm()));
      } else if (cfg.gps_surface_period_s > 0.0 && since_gps_s >= cfg.gps_surface_period_s) {
        StartSurfacing(Phase::kGpsSurfacing, c.t_s, out);
      }
    }
    if (phase_ == Phase::kGpsSurfacing) {
      const Status s = SurfaceStep(c, out);
      if (s == Status::kDone) {
        SetPhase(Phase::kMidcourse, c.t_s, out, "resume=1");
      } else if (s == Status::kTimedOut) {
        return Abort("surface_timeout", c, out);
      }
    }
    if (phase_ == Phase::kTerminalHoming) {
      if (have_fix_ && range_m_ < cfg.r2_m) {
        EnterHandshake(c, out);
      } else if (c.t_s - last_fix_s_ >= cfg.dat_loss_timeout_s) {
        ++homing_retries_;
        out->events.push_back("event=DAT_LOST since_s=" + F(c.t_s - last_fix_s_) +
                              " retry=" + std::to_string(homing_retries_));
        if (homing_retries_ > cfg.max_homing_retries) return Abort("dat_lost", c, out);
        StartSurfacing(Phase::kSurfaceForFix, c.t_s, out, "retry=" + std::to_string(homing_retries_));
      } else if (c.t_s - homing_start_s_ >= cfg.homing_timeout_s) {
        return Abort("homing_timeout", c, out);
      } else {
        Pursue(c, out, slow_ ? cfg.slow_speed_mps : cfg.fast_speed_mps);
        Ping(c, out);
      }
    }
    if (phase_ == Phase::kSurfaceForFix) {
      const Status s = SurfaceStep(c, out);
      if (s == Status::kDone) {
        EnterMidcourse(c, out);
        // The same window's setpoint: already on the way back down.
        const Eigen::Vector2d wp = c.dr.ToNe(cfg.rendezvous.lat_deg, cfg.rendezvous.lon_deg);
        GotoStep(wp, TransitDepth(cfg), cfg.speed_mps, cfg.waypoint_radius_m, c.nav, &out->sp);
      } else if (s == Status::kTimedOut) {
        return Abort("surface_timeout", c, out);
      }
    }
    if (phase_ == Phase::kHandshake) {
      if (acked) {
        out->events.push_back("event=ACK_RECEIVED from=" + std::to_string(cfg.partner_address) +
                              " attempt=" + std::to_string(attempt_));
        SetPhase(Phase::kDone, c.t_s, out, "range_m=" + F(range_m_));
      } else if (c.t_s - relieve_sent_s_ >= cfg.ack_timeout_s) {
        if (attempt_ > cfg.handshake_retries) {
          out->events.push_back("event=HANDSHAKE_TIMEOUT attempt=" + std::to_string(attempt_) + " final=1");
          return Abort("handshake_failed", c, out);
        }
        out->events.push_back("event=HANDSHAKE_TIMEOUT attempt=" + std::to_string(attempt_) +
                              " retry=" + std::to_string(attempt_));
        SendRelieve(c, out);
      }
      if (phase_ == Phase::kHandshake) {
        Pursue(c, out, cfg.slow_speed_mps);
        if (cfg.ping_during_handshake) Ping(c, out);
      }
    }
    if (phase_ == Phase::kDone) {
      if (cfg.done_duration_s > 0.0 && InPhase(c.t_s) >= cfg.done_duration_s) {
        out->events.push_back("event=MISSION_COMPLETE");
        StartSurfacing(Phase::kSurfacing, c.t_s, out);
      } else {
        out->sp = yoyo_.Step(cfg, c.nav, cfg.speed_mps);
      }
    }
    if (phase_ == Phase::kSurfacing || phase_ == Phase::kSurfaced || phase_ == Phase::kAborted) {
      FinalSurfaceStep(c, out);
    }
  }

 private:
  static double TransitDepth(const ControllerConfig& cfg) { return cfg.depth_m; }
  static double HomingDepth(const ControllerConfig& cfg) {
    return std::isfinite(cfg.homing_depth_m) ? cfg.homing_depth_m : cfg.depth_m;
  }

  void EnterMidcourse(const MissionContext& c, MissionStep* out) {
    midcourse_start_s_ = c.t_s;
    SetPhase(Phase::kMidcourse, c.t_s, out,
             "lat_deg=" + F(c.cfg.rendezvous.lat_deg, 6) + " lon_deg=" + F(c.cfg.rendezvous.lon_deg, 6));
  }
  void EnterHoming(const MissionContext& c, MissionStep* out, const std::string& details) {
    if (!homing_started_) homing_start_s_ = c.t_s;
    homing_started_ = true;
    last_fix_s_ = c.t_s;        // the DAT-loss clock starts now
    have_fix_ = false;
    slow_ = false;
    bearing_rad_ = c.nav.yaw_rad;  // until the first fix: keep going as we were
    last_ping_s_ = -std::numeric_limits<double>::infinity();
    SetPhase(Phase::kTerminalHoming, c.t_s, out, details);
  }
  void EnterHandshake(const MissionContext& c, MissionStep* out) {
    SetPhase(Phase::kHandshake, c.t_s, out, "range_m=" + F(range_m_));
    attempt_ = 0;
    SendRelieve(c, out);
  }
  void SendRelieve(const MissionContext& c, MissionStep* out) {
    ++attempt_;
    relieve_sent_s_ = c.t_s;
    out->tx.push_back(Message(c.cfg.partner_address, RelievePayload(c.in.modem_address)));
    out->events.push_back("event=RELIEVE_SENT to=" + std::to_string(c.cfg.partner_address) +
                          " attempt=" + std::to_string(attempt_));
  }
  void Abort(const std::string& reason, const MissionContext& c, MissionStep* out) {
    out->events.push_back("event=ABORT reason=" + reason);
    StartSurfacing(Phase::kAborted, c.t_s, out, "reason=" + reason);
    FinalSurfaceStep(c, out);
  }
  void Ping(const MissionContext& c, MissionStep* out) {
    // Small slack so a period that is a whole number of windows is not lost to rounding.
    if (c.t_s - last_ping_s_ >= c.cfg.dat_ping_period_s - 1e-6) {
      out->dat_ping_target = c.cfg.partner_address;
      last_ping_s_ = c.t_s;
    }
  }
  // Pure pursuit: the commanded yaw is the yaw at the fix plus the measured azimuth.
  void Pursue(const MissionContext& c, MissionStep* out, double speed_mps) {
    out->sp = Setpoint{};
    out->sp.speed_mps = speed_mps;
    out->sp.steer = SteerMode::kHeading;
    out->sp.heading_rad = bearing_rad_;
    out->sp.vertical = VerticalMode::kDepth;
    out->sp.depth_m = HomingDepth(c.cfg);
  }
  void ReadDat(const MissionContext& c, MissionStep* out) {
    for (const DatFix& f : c.in.dat) {
      if (f.target_address != c.cfg.partner_address || !f.valid || !std::isfinite(f.range_m)) continue;
      bearing_rad_ = WrapAngle(c.nav.yaw_rad + f.azimuth_rad);
      range_m_ = f.range_m;
      last_fix_s_ = c.t_s;
      if (!first_fix_reported_) {
        first_fix_reported_ = true;
        out->events.push_back("event=FIRST_DAT_FIX range_m=" + F(f.range_m) +
                              " azimuth_deg=" + F(f.azimuth_rad / kDegToRad));
      }
      have_fix_ = true;
      if (!slow_ && range_m_ < c.cfg.r1_m) {
        slow_ = true;
        out->events.push_back("event=SLOW_DOWN range_m=" + F(range_m_));
      }
    }
  }
  bool ReadAck(const MissionContext& c) const {
    for (const ModemMessage& m : c.in.rx) {
      if (m.dst_address != -1 && m.dst_address != c.in.modem_address) continue;
      const auto sv = ParsePayload(PayloadText(m), "ACK");
      if (sv && *sv == c.cfg.partner_address) return true;
    }
    return false;
  }

  double midcourse_start_s_{0.0};
  bool homing_started_{false};
  double homing_start_s_{0.0};
  double last_fix_s_{0.0};
  double last_ping_s_{-std::numeric_limits<double>::infinity()};
  bool have_fix_{false};
  bool first_fix_reported_{false};
  bool slow_{false};
  double bearing_rad_{0.0};
  double range_m_{std::numeric_limits<double>::infinity()};
  int homing_retries_{0};
  int attempt_{0};
  double relieve_sent_s_{0.0};
  YoyoBehaviour yoyo_;
};

}  // namespace

std::unique_ptr<Mission> MakeMission(const ControllerConfig& cfg) {
  switch (cfg.mission) {
    case MissionKind::kYoyo:
    case MissionKind::kHoldDepth:
    case MissionKind::kDrift:
      return std::make_unique<TimedMission>(cfg.mission);
    case MissionKind::kWaypoints:
      return std::make_unique<WaypointsMission>();
    case MissionKind::kHotbunkSv:
      return std::make_unique<HotbunkSvMission>();
    case MissionKind::kHotbunkRv:
      return std::make_unique<HotbunkRvMission>();
    case MissionKind::kExternal:
      break;
  }
  throw std::invalid_argument("mission 'external' has no built-in controller");
}

}  // namespace shoal::controller
