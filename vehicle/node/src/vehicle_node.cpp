#include "shoal/vehicle/vehicle_node.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <utility>

#include <shoal/tile_request_t.hpp>
#include <shoal/tile_t.hpp>

#include "shoal/codec/acoustic.hpp"
#include "shoal/codec/vehicle_state.hpp"
#include "shoal/tiles/tile_wire.hpp"
#include "shoal/vehicle/model_loader.hpp"
#include "shoal/world/random.hpp"
#include "shoal/world/tile_source.hpp"
#include "shoal/world/tile_transfer.hpp"
#include "shoal/world/tiled_seabed.hpp"

namespace shoal::vehicle {
namespace {

// Seabed that a substep may query: the DVL's slant range (80 m at 30 deg
// from vertical reaches 40 m sideways), one substep of motion and a margin.
constexpr double kSeabedRadius_m = 80.0 * 0.5 + 10.0;
// Tiles are read (or fetched from the server) this far ahead along the
// velocity, so that a substep finds them resident and never waits on a load.
constexpr double kPrefetchHorizon_s = 120.0;
// Tiles over LCM: the wire mapping is shared with the server (environment/tiles).
constexpr const char* kTileRequestChannel = tiles::kRequestChannel;

bool TilesFromServer(const runtime::Scenario& s, bool option) { return option || s.world.tiles_from_server; }

world::TileChunk ChunkFromWire(const shoal::tile_t& m) { return tiles::FromWire(m); }

// COMMAND as the command check reads it (command_check.hpp): the one place
// the vehicle takes a vehicle_command_t apart.
CommandRequest RequestOf(const shoal::vehicle_command_t& cmd) {
  CommandRequest req;
  req.value = {cmd.prop_omega_radps, cmd.rudder_rad, cmd.elevator_rad, cmd.mass_position_m, cmd.vbs_delta_m3};
  req.drop_weight = cmd.drop_weight;
  req.dat_ping_target = cmd.dat_ping_target;
  for (const auto& f : cmd.tx) req.tx_dst_address.push_back(f.dst_address);
  return req;
}

InitialState Initial(const VehicleSpec& s) {
  InitialState i;
  i.p_ned_m = s.p_ned_m;
  i.rpy_rad = s.rpy_rad;
  i.v_body_mps = {s.speed_mps, 0.0, 0.0};
  return i;
}

}  // namespace

VehicleNode::VehicleNode(runtime::Bus& bus, const runtime::Scenario& scenario, const VehicleSpec& spec,
                         VehicleNodeOptions options, std::unique_ptr<WaterField> water)
    : bus_(bus),
      spec_(spec),
      opt_(std::move(options)),
      participant_(bus, spec.name, "vehicle", opt_.run_id, opt_.timing),
      params_(LoadVehicleModel(spec.model_file)),
      frame_({scenario.world.origin_lat_deg, scenario.world.origin_lon_deg, 0.0}),
      sim_(params_, Initial(spec)),
      sensors_(params_, opt_.seed, spec.name, frame_),
      water_(std::move(water)),
      window_utime_(scenario.window_utime),
      substep_utime_(scenario.substep_utime),
      faults_(scenario.FaultsFor(spec.name, {"thrust_factor", "kill"})),
      acomms_(bus, spec.name + ".ACOMMS", opt_.run_id, &participant_.stats(), [this] { Advance(); }, opt_.timing),
      commands_(bus, spec.name + ".COMMAND", opt_.run_id, &participant_.stats(), [this] { Advance(); }, opt_.timing),
      nav_out_(bus, spec.name + ".NAV", opt_.run_id, &participant_) {
  tile_radius_m_ = scenario.world.tile_radius_m;
  if (!scenario.world.bathymetry.empty() && TilesFromServer(scenario, opt_.tiles_from_server)) {
    // The index, then the tiles, come from the environment server; no window
    // integrates before the tiles under the vehicle are here (StageTiles0).
    tile_fetcher_ = std::make_unique<world::TileFetcher>(opt_.timing.resend_after);
    tile_fetcher_->Need({world::kIndexLevel, 0, 0});
    bus_.Subscribe<shoal::tile_t>(spec.name + ".TILE", [this](const shoal::tile_t& m, const std::string&) {
      if (m.run_id == opt_.run_id) tile_fetcher_->Receive(ChunkFromWire(m));
    });
  } else if (!scenario.world.bathymetry.empty()) {
    auto source = std::make_shared<world::FileTileSource>(scenario.Resolve(scenario.world.bathymetry));
    world::TileCacheParams cp;
    // Prefetch hands the tiles ahead to the loader thread (idle priority),
    // which reads them with O_DIRECT (Tile::Read): the disk writes them into
    // memory while the physics runs, so no substep waits on disk and none
    // loses its caches to a copy (vehicle/bench/seabed_steps_bench.cpp: Arg 1
    // keeps substeps during tile changes within 1.3-1.7x the median; reading
    // inline at window starts, Arg 2, costs the next substep 2-3x). Results
    // do not depend on it.
    cp.background_loading = true;
    tiled_seabed_ = std::make_unique<world::TiledSeabed>(source->ReadIndex(), source, frame_.origin(), cp);
    seabed_ = tiled_seabed_.get();
    EnsureSeabed();
  } else {
    flat_seabed_ = std::make_unique<world::FlatSeabed>(scenario.world.seabed_depth_m);
    seabed_ = flat_seabed_.get();
  }
  sim_.SetSeabed(seabed_);
  bus_.Subscribe<shoal::vehicle_command_t>(
      commands_.channel(), [this](const shoal::vehicle_command_t& m, const std::string&) { NoteCommand(m); });
  clamps_.run_id = opt_.run_id;
  clamps_.vehicle = spec_.name;
  water_->OnReady([this] { Advance(); });
  // The controller is a black box: a STATE it did not answer is re-sent (it
  // answers a repeat with its cached COMMAND), on the COMMAND inbox's timer.
  commands_.SetReRequest([this] { bus_.Publish(spec_.name + ".STATE", state_msg_); });
  participant_.DeclareOutputs({spec_.name + ".STATE", spec_.name + ".NAV"});
  participant_.OnWindow([this](const runtime::Window& w) { StartWindow(w); });
}

VehicleNode::~VehicleNode() = default;

bool VehicleNode::EnsureSeabed() {
  if (tile_fetcher_ && !tiled_seabed_) {  // the index has not arrived yet
    SendTileRequests(runtime::WallClock::now());
    waiting_on_tiles_ = true;
    participant_.SetWaitingOn(spec_.name + ".TILE");
    return false;
  }
  if (!tiled_seabed_) return true;
  const Eigen::Vector3d p = sim_.position_ned_m();
  if (tile_fetcher_ && !tiled_seabed_->Covers(p.x(), p.y(), kSeabedRadius_m)) {
    for (const world::TileRef& r : tiled_seabed_->Want(p.x(), p.y(), kSeabedRadius_m)) {
      tile_fetcher_->Need({r.level->level, r.key.i, r.key.j});
    }
    SendTileRequests(runtime::WallClock::now());
    waiting_on_tiles_ = true;
    participant_.SetWaitingOn(spec_.name + ".TILE");
    return false;
  }
  tiled_seabed_->Ensure(p.x(), p.y(), kSeabedRadius_m);  // resident already over LCM: no source touched
  if (waiting_on_tiles_) {
    waiting_on_tiles_ = false;
    participant_.SetWaitingOn("");
  }
  return true;
}

void VehicleNode::PrefetchSeabed() {
  if (!tiled_seabed_) return;
  const TruthState t = sim_.truth();
  const Eigen::Vector3d v = t.r_ned_from_body * t.v_body_mps;
  tiled_seabed_->Prefetch(t.p_ned_m.x(), t.p_ned_m.y(), v.x(), v.y(), kPrefetchHorizon_s, tile_radius_m_);
  if (!tile_fetcher_) return;
  for (const world::TileRef& r : tiled_seabed_->MissingOnPath()) {
    tile_fetcher_->Need({r.level->level, r.key.i, r.key.j});
  }
  SendTileRequests(runtime::WallClock::now());
}

void VehicleNode::SendTileRequests(runtime::WallClock::time_point now) {
  if (!tile_fetcher_) return;
  for (const world::TileChunkRequest& r : tile_fetcher_->Due(now)) {
    shoal::tile_request_t m{};
    m.utime = window_.t0_utime;
    m.run_id = opt_.run_id;
    m.sender = spec_.name;
    m.seq = tile_request_seq_++;
    m.level = r.id.level;
    m.tile_i = r.id.i;
    m.tile_j = r.id.j;
    m.chunks.assign(r.chunks.begin(), r.chunks.end());
    m.n_chunks = static_cast<std::int32_t>(m.chunks.size());
    bus_.Publish(kTileRequestChannel, m);
  }
}

void VehicleNode::PollTiles(runtime::WallClock::time_point now) {
  if (!tile_fetcher_) return;
  bool arrived = false;
  for (auto& [id, bytes] : tile_fetcher_->TakeComplete()) {
    arrived = true;
    if (id.level == world::kIndexLevel) {
      world::TileCacheParams cp;
      cp.background_loading = false;
      tiled_seabed_ = std::make_unique<world::TiledSeabed>(
          world::ParseTileIndex(std::string(bytes.begin(), bytes.end()), "tile index from the environment server"),
          nullptr, frame_.origin(), cp);
      seabed_ = tiled_seabed_.get();
      sim_.SetSeabed(seabed_);
    } else if (tiled_seabed_) {
      tiled_seabed_->Offer(world::Tile::FromBytes(std::move(bytes), world::ToString(id) + " from the environment server"));
    }
  }
  SendTileRequests(now);
  if (const auto due = tile_fetcher_->NextDue(); due != world::TileFetcher::Clock::time_point::max()) bus_.WakeBy(due);
  if (arrived && waiting_on_tiles_) Advance();
}

void VehicleNode::StartWindow(const runtime::Window& w) {
  if (stage_ == Stage::kIntegrating || muted_ || aborting_) return;
  window_ = w;
  stage_ = opt_.acoustics && w.t0_utime > 0 ? Stage::kAcomms : Stage::kTiles0;
  if (stage_ == Stage::kAcomms) acomms_.Want(w.t0_utime, runtime::WallClock::now());
  Advance();
}

void VehicleNode::Advance() {
  // While the pool integrates, the vehicle's state is the pool item's.
  if (stage_ == Stage::kIntegrating) return;
  if (muted_ || aborting_ || !participant_.in_window()) return;
  for (;;) {
    bool go = false;
    switch (stage_) {
      case Stage::kIdle: return;
      case Stage::kAcomms: go = StageAcomms(); break;
      case Stage::kTiles0: go = StageTiles0(); break;
      case Stage::kWater0: go = StageWater0(); break;
      case Stage::kCommand: go = StageCommand(); break;
      case Stage::kIntegrate: go = StageIntegrate(); break;
      case Stage::kIntegrating: return;  // on the pool: its finish goes on
    }
    if (!go) return;
  }
}

bool VehicleNode::StageAcomms() {
  if (!acomms_.Has(window_.t0_utime)) {
    participant_.SetWaitingOn(acomms_.channel());
    return false;
  }
  acomms_.Satisfied();
  stage_ = Stage::kTiles0;
  return true;
}

bool VehicleNode::StageTiles0() {
  if (!EnsureSeabed()) return false;  // the t0 sensors (DVL) query the seabed
  PrefetchSeabed();
  stage_ = Stage::kWater0;
  return true;
}

bool VehicleNode::StageWater0() {
  if (next_state_utime_ == window_.t0_utime) {
    // Built on the pool at the end of the last window, from the same state.
    water_now_ = next_water_;
    std::swap(state_msg_, next_state_);  // next_state_ is built anew (BuildState resets it) before its next use
    pose_t0_ = next_pose_t0_;
  } else {
    if (!water_->Sample(sim_.position_ned_m(), window_.t0_utime, &water_now_)) {
      participant_.SetWaitingOn(spec_.name + ".ENV");
      return false;
    }
    // A start through the water: the vehicle moves with it from t = 0 on,
    // in this first STATE too (the first substep samples the same water).
    sim_.StartInWater(water_now_.current_ned_mps);
    BuildState(window_.t0_utime, water_now_, &state_msg_, &pose_t0_);
  }
  next_state_utime_ = -1;
  PublishState();
  commands_.Want(window_.t0_utime, runtime::WallClock::now());
  stage_ = Stage::kCommand;
  return true;
}

void VehicleNode::BuildState(std::int64_t utime, const WaterSample& water, shoal::vehicle_state_t* out,
                             shoal::vehicle_pose_t* pose) {
  const TruthState truth = sim_.truth();
  const SensorReadings& r = sensors_.Update(utime, truth, sim_.actuators(), sim_.battery(), water, seabed_);
  shoal::vehicle_state_t& m = *out;
  m = shoal::vehicle_state_t{};
  codec::SensorsToWire(r, &m);  // r.utime = utime
  m.run_id = opt_.run_id;
  m.vehicle = spec_.name;
  m.vbs_neutral_m3 = params_.vbs.neutral_volume_m3;
  m.modem_address = spec_.modem_address;
  auto& t = m.truth;
  t.utime = truth.utime;
  for (int i = 0; i < 3; ++i) {
    t.p_ned_m[i] = truth.p_ned_m[i];
    t.rpy_rad[i] = truth.rpy_rad[i];
    t.v_body_mps[i] = truth.v_body_mps[i];
    t.w_body_radps[i] = truth.w_body_radps[i];
    t.v_water_body_mps[i] = truth.v_water_body_mps[i];
  }
  const auto g = frame_.LatLonOf(truth.p_ned_m.x(), truth.p_ned_m.y());  // flat frame (world/geodesy.hpp)
  t.lat_deg = g.lat_deg;
  t.lon_deg = g.lon_deg;
  t.depth_m = truth.depth_m();
  t.seabed_contact_substeps = truth.seabed_contact_substeps;
  *pose = Pose(utime);
}

void VehicleNode::PublishState() {
  shoal::vehicle_state_t& m = state_msg_;
  m.seq = state_seq_++;
  m.window_us = window_.t1_utime - window_.t0_utime;
  if (const auto* d = acomms_.Get(window_.t0_utime)) {
    m.rx = d->rx;
    m.n_rx = static_cast<std::int32_t>(m.rx.size());
    m.dat = d->dat;
    m.n_dat = static_cast<std::int32_t>(m.dat.size());
    acomms_.DropBefore(window_.t0_utime);
  }
  bus_.Publish(spec_.name + ".STATE", m);
}

bool VehicleNode::StageCommand() {
  const shoal::vehicle_command_t* c = commands_.Get(window_.t0_utime);
  if (!c) {
    participant_.SetWaitingOn(CommandWaitText());
    return false;
  }
  commands_.Satisfied();
  command_msg_ = *c;
  accepted_utime_ = c->utime;
  // DropBefore frees the inbox entry `c` points at: read the copy from here on.
  commands_.DropBefore(window_.t0_utime + 1);
  const shoal::vehicle_command_t& cmd = command_msg_;
  const CommandVerdict verdict = CheckCommand(params_, RequestOf(cmd));
  const std::string controller = cmd.sender.empty() ? spec_.name + ".controller" : cmd.sender;
  if (!verdict.error.empty()) {
    char when[64];
    std::snprintf(when, sizeof when, " (t0 = %.3f s)", static_cast<double>(window_.t0_utime) * 1e-6);
    AbortRun(controller, commands_.channel() + " from '" + controller + "' in window " + std::to_string(window_.index) +
                             when + ": " + verdict.error);
    return false;
  }
  CountClamps(verdict, cmd);
  const bool dropped = cmd_.drop_weight_released;
  cmd_ = verdict.command;
  cmd_.drop_weight_released = dropped || verdict.command.drop_weight_released;
  dat_ping_target_ = verdict.dat_ping_target;
  substep_t_ = window_.t0_utime;
  participant_.SetWaitingOn("");
  stage_ = Stage::kIntegrate;
  return true;
}

void VehicleNode::NoteCommand(const shoal::vehicle_command_t& m) {
  // A late copy of a COMMAND already used (a retransmission) is not mis-stamped.
  if (m.run_id == opt_.run_id && m.utime <= accepted_utime_) return;
  if (m.run_id != opt_.run_id) {
    ++foreign_commands_;
    foreign_run_id_ = m.run_id;
  } else {
    heard_command_ = true;
    heard_utime_ = m.utime;
    heard_sender_ = m.sender;
  }
  if (stage_ == Stage::kCommand) participant_.SetWaitingOn(CommandWaitText());
}

std::string VehicleNode::CommandWaitText() const {
  const std::string want = std::to_string(window_.t0_utime);
  if (heard_command_ && heard_utime_ != window_.t0_utime) {
    return commands_.channel() + " (got COMMAND utime " + std::to_string(heard_utime_) + " from '" + heard_sender_ +
           "', waiting for " + want + ": COMMAND.utime must equal STATE.utime)";
  }
  if (!heard_command_ && foreign_commands_ > 0) {
    return commands_.channel() + " (got " + std::to_string(foreign_commands_) + " COMMANDs of run_id '" +
           foreign_run_id_ + "', waiting for run_id '" + opt_.run_id + "' utime " + want +
           ": COMMAND.run_id must equal STATE.run_id)";
  }
  return commands_.channel();
}

void VehicleNode::CountClamps(const CommandVerdict& v, const shoal::vehicle_command_t& m) {
  const CommandRanges ranges = RangesFor(params_);
  std::int64_t* counts[kCommandFields] = {&clamps_.prop_omega_radps, &clamps_.rudder_rad, &clamps_.elevator_rad,
                                          &clamps_.mass_position_m, &clamps_.vbs_delta_m3};
  const double values[kCommandFields] = {m.prop_omega_radps, m.rudder_rad, m.elevator_rad, m.mass_position_m,
                                         m.vbs_delta_m3};
  bool any = false;
  for (int i = 0; i < kCommandFields; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!v.clamped[k]) continue;
    any = true;
    ++*counts[i];
    if (clamp_reported_[k]) continue;
    clamp_reported_[k] = true;
    const auto f = static_cast<CommandField>(i);
    const FieldRange& lim = ranges.limit[k];
    std::fprintf(stderr,
                 "shoal-vehicle %s: COMMAND %s = %g %s from '%s' (window %lld, t0 = %.3f s) clamped to the physical "
                 "limit [%g, %g]; later clamps are counted in %s.CLAMPS and summary.json\n",
                 spec_.name.c_str(), CommandFieldName(f), values[i], CommandFieldUnit(f), m.sender.c_str(),
                 static_cast<long long>(window_.index), static_cast<double>(window_.t0_utime) * 1e-6, lim.lo, lim.hi,
                 spec_.name.c_str());
  }
  if (!any) return;
  clamps_.utime = window_.t0_utime;
  clamps_.controller = m.sender;
  bus_.Publish(spec_.name + ".CLAMPS", clamps_);
}

void VehicleNode::AbortRun(const std::string& culprit, const std::string& reason) {
  if (aborting_) return;
  aborting_ = true;
  stage_ = Stage::kIdle;
  std::fprintf(stderr, "shoal-vehicle %s: aborting the run: %s\n", spec_.name.c_str(), reason.c_str());
  abort_msg_.utime = window_.t0_utime;
  abort_msg_.run_id = opt_.run_id;
  abort_msg_.sender = spec_.name;
  abort_msg_.culprit = culprit;
  abort_msg_.last_window = -1;  // a controller finishes no windows
  abort_msg_.reason = reason;
  bus_.Publish("SHOAL_ABORT", abort_msg_);
  next_abort_resend_ = runtime::WallClock::now() + opt_.timing.resend_after;
}

void VehicleNode::ApplyFaults(std::int64_t utime) {
  while (next_fault_ < faults_.size() && faults_[next_fault_].at_utime <= utime) {
    const auto& f = faults_[next_fault_++];
    if (f.kind == "thrust_factor") sim_.SetThrustFactor(f.value);
    if (f.kind == "kill") {
      if (opt_.kill_exits_process) std::_Exit(9);
      muted_ = true;  // embedded: the node falls silent, as a dead process would
    }
  }
}

bool VehicleNode::SubstepsAreOwnWork() const {
  // A tiled seabed reads tiles (files or the environment server) as the
  // vehicle moves: such windows integrate inline.
  return water_->OwnWork() && !tiled_seabed_ && !tile_fetcher_;
}

bool VehicleNode::StageIntegrate() {
  if (pool_ && SubstepsAreOwnWork()) {
    // On the pool (a worker may start at once, while the loop dispatches
    // the other vehicles' messages); the NAV and DONE follow on the loop's
    // thread, in the order the vehicles got here, once the queue is empty.
    stage_ = Stage::kIntegrating;
    substeps_done_ = false;
    pool_->Submit([this] {
                    substeps_done_ = IntegrateSubsteps(/*on_pool=*/true);
                    if (substeps_done_) {
                      PrepareFinish();
                      PrepareNextState();
                    }
                  },
                  [this] {
                    if (stage_ != Stage::kIntegrating) return;
                    stage_ = Stage::kIntegrate;
                    if (substeps_done_) {
                      FinishWindow();
                    } else if (!muted_) {
                      Advance();  // a substep had to wait (not for own-work water): inline from here
                    }
                  });
    return false;
  }
  if (IntegrateSubsteps(/*on_pool=*/false)) {
    PrepareFinish();
    FinishWindow();
  }
  return false;
}

bool VehicleNode::IntegrateSubsteps(bool on_pool) {
  const double dt_s = static_cast<double>(substep_utime_) * 1e-6;
  while (substep_t_ < window_.t1_utime) {
    ApplyFaults(substep_t_);
    if (muted_) return false;
    WaterSample w;
    if (!water_->Sample(sim_.position_ned_m(), substep_t_, &w)) {
      if (!on_pool) participant_.SetWaitingOn(spec_.name + ".ENV");  // the participant is the loop's
      return false;
    }
    if (!on_pool && !EnsureSeabed()) return false;  // resumes at this substep when the tiles arrive
    // The last substep of a window may be shorter when windows are not a
    // multiple of the substep (next-event scheduling).
    const std::int64_t step = std::min(substep_utime_, window_.t1_utime - substep_t_);
    sim_.Step(cmd_, w, step == substep_utime_ ? dt_s : static_cast<double>(step) * 1e-6);
    water_now_ = w;
    substep_t_ += step;
  }
  return true;
}

void VehicleNode::PrepareFinish() {
  finish_hash_ = StateHash();
  if (!opt_.acoustics) return;
  shoal::vehicle_nav_t& nav = finish_nav_;
  nav = shoal::vehicle_nav_t{};
  nav.utime = window_.t1_utime;
  nav.run_id = opt_.run_id;
  nav.sender = spec_.name;
  nav.seq = window_.index;
  nav.modem_address = spec_.modem_address;
  nav.pose_t0 = pose_t0_;
  nav.pose_t1 = Pose(window_.t1_utime);
  nav.temperature_degc = water_now_.temperature_degc;
  nav.salinity_psu = water_now_.salinity_psu;
  nav.tx = command_msg_.tx;
  for (auto& f : nav.tx) {
    f.utime = window_.t0_utime;
    f.src_address = spec_.modem_address;
    f.size = static_cast<std::int32_t>(f.payload.size());
  }
  nav.n_tx = static_cast<std::int32_t>(nav.tx.size());
  nav.dat_ping_target = dat_ping_target_;
}

void VehicleNode::PrepareNextState() {
  // The next window starts where this one ends (docs/PROTOCOL.md): its t0
  // sensors read this state. Only for own-work water (a pure sample).
  if (!water_->Sample(sim_.position_ned_m(), window_.t1_utime, &next_water_)) return;
  BuildState(window_.t1_utime, next_water_, &next_state_, &next_pose_t0_);
  next_state_utime_ = window_.t1_utime;
}

void VehicleNode::FinishWindow() {
  if (participant_.ended()) {  // the run ended (ABORT, RUN_END) while the pool integrated: nothing more to say
    stage_ = Stage::kIdle;
    return;
  }
  if (muted_ || aborting_) return;
  if (opt_.acoustics) nav_out_.Publish(finish_nav_);
  stage_ = Stage::kIdle;
  participant_.Finish(window_.t1_utime + window_utime_, finish_hash_);
}

shoal::vehicle_pose_t VehicleNode::Pose(std::int64_t utime) const {
  const TruthState t = sim_.truth();
  world::Pose p;
  p.p_ned_m = t.p_ned_m;
  p.rpy_rad = t.rpy_rad;
  p.v_ned_mps = t.r_ned_from_body * t.v_body_mps;
  return codec::ToWire(utime, p);
}

std::uint64_t VehicleNode::StateHash() const {
  const TruthState t = sim_.truth();
  std::uint64_t h = world::HashName(spec_.name);
  for (int i = 0; i < 3; ++i) {
    h = world::Mix64(h ^ world::Bits(t.p_ned_m[i]));
    h = world::Mix64(h ^ world::Bits(t.rpy_rad[i]));
    h = world::Mix64(h ^ world::Bits(t.v_body_mps[i]));
    h = world::Mix64(h ^ world::Bits(t.w_body_radps[i]));
  }
  return h;
}

void VehicleNode::Poll(runtime::WallClock::time_point now) {
  if (stage_ == Stage::kIntegrating) {  // the pool item has the vehicle's state: only the protocol's timers
    participant_.Poll(now);
    return;
  }
  if (muted_) return;
  participant_.Poll(now);
  if (aborting_) {
    // Until the run's ABORT comes back (ours, looped back, or the orchestrator's).
    if (!participant_.ended() && now >= next_abort_resend_) {
      bus_.Publish("SHOAL_ABORT", abort_msg_);
      next_abort_resend_ = now + opt_.timing.resend_after;
    }
    if (!participant_.ended()) bus_.WakeBy(next_abort_resend_);
    return;
  }
  water_->Poll();
  PollTiles(now);
  acomms_.Poll(now, spec_.name);
  if (stage_ == Stage::kCommand) commands_.Poll(now, spec_.name);
}

}  // namespace shoal::vehicle
