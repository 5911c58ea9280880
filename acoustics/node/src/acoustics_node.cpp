#include "shoal/acoustics/acoustics_node.hpp"

#include <cmath>
#include <limits>
#include <string_view>

#include <shoal/abort_t.hpp>
#include <shoal/acoustic_frames_t.hpp>

#include "shoal/codec/acoustic.hpp"
#include "shoal/world/random.hpp"

namespace shoal::acoustics {
namespace {

bool Finite(const double (&v)[3]) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }

shoal::acoustic_reception_t ToReception(const Reception& r) {
  shoal::acoustic_reception_t m{};
  m.utime = r.utime;
  m.send_utime = r.send_utime;
  m.tx_start_utime = std::llround(r.tx_start_s * 1e6);
  m.kind = static_cast<std::int8_t>(r.kind);
  m.src_address = r.src_address;
  m.dst_address = r.dst_address;
  m.rx_address = r.rx_address;
  m.message_id = r.message_id;
  m.size = r.size;
  m.outcome = static_cast<std::int8_t>(r.outcome);
  m.range_m = r.range_m;
  return m;
}

// A message's wire encoding: every field, bit-exact.
template <class Msg>
std::vector<char> WireBytes(const Msg& m) {
  std::vector<char> buf(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(buf.data(), 0, static_cast<int>(buf.size()));
  return buf;
}

template <class Msg>
std::uint64_t WireHash(const Msg& m) {
  const std::vector<char> buf = WireBytes(m);
  return world::HashName(std::string_view(buf.data(), buf.size()));
}

bool SameProfile(const SoundSpeedParams& a, const SoundSpeedParams& b) {
  if (a.model != b.model || a.constant_mps != b.constant_mps || a.profile.size() != b.profile.size()) return false;
  for (std::size_t i = 0; i < a.profile.size(); ++i) {
    const TsSample &x = a.profile[i], &y = b.profile[i];
    if (x.depth_m != y.depth_m || x.temperature_degc != y.temperature_degc || x.salinity_psu != y.salinity_psu) {
      return false;
    }
  }
  return true;
}

}  // namespace

shoal::acoustic_stats_t ToStatsMessage(const ModemStats& t) {
  shoal::acoustic_stats_t s{};
  s.sender = kAcousticsNodeName;
  s.sent = static_cast<std::int64_t>(t.frames_sent + t.dat_pings + t.dat_replies);
  s.delivered = static_cast<std::int64_t>(t.delivered);
  s.lost_range = static_cast<std::int64_t>(t.lost_range);
  s.lost_noise = static_cast<std::int64_t>(t.lost_noise);
  s.lost_collision = static_cast<std::int64_t>(t.lost_collision);
  s.lost_half_duplex = static_cast<std::int64_t>(t.lost_half_duplex);
  s.lost_modem_off = static_cast<std::int64_t>(t.lost_modem_off);
  s.lost_fault = static_cast<std::int64_t>(t.lost_fault);
  s.rejected_modem_off = static_cast<std::int64_t>(t.rejected_modem_off);
  s.rejected_oversize = static_cast<std::int64_t>(t.rejected_oversize);
  s.dat_fixes = static_cast<std::int64_t>(t.dat_fixes);
  s.dat_timeouts = static_cast<std::int64_t>(t.dat_timeouts);
  return s;
}

struct AcousticsNode::Peer {
  Peer(runtime::Bus& bus, const VehicleAcoustics& v, const std::string& run_id, const runtime::Participant* owner)
      : name(v.name), has_modem(v.has_modem), address(v.modem.address),
        acomms(bus, v.name + ".ACOMMS", run_id, owner) {}

  std::string name;
  bool has_modem{false};
  std::int32_t address{-1};
  std::unique_ptr<runtime::Inbox<shoal::vehicle_nav_t>> nav;  // vehicles with a modem only
  runtime::StreamCache<shoal::acoustic_delivery_t> acomms;
  std::int64_t last_pose_utime{std::numeric_limits<std::int64_t>::min()};
};

AcousticsNode::AcousticsNode(runtime::Bus& bus, const runtime::Scenario& scenario, std::string run_id,
                             std::uint64_t seed, runtime::ProtocolTiming timing)
    : bus_(bus),
      setup_(LoadAcousticsSetup(scenario)),
      window_utime_(scenario.window_utime),
      participant_(bus, kAcousticsNodeName, "acoustics", run_id, timing),
      stats_out_(bus, kStatsChannel, run_id, &participant_),
      hash_(world::Mix64(seed ^ world::HashName(kAcousticsNodeName))) {
  std::vector<ModemParams> modems;
  for (const VehicleAcoustics& v : setup_.vehicles) {
    auto peer = std::make_unique<Peer>(bus, v, run_id, &participant_);
    if (v.has_modem) {
      modems.push_back(v.modem);
      peer->nav = std::make_unique<runtime::Inbox<shoal::vehicle_nav_t>>(
          bus, v.name + ".NAV", run_id, &participant_.stats(), [this] { TryProcess(); }, timing);
    }
    peers_.push_back(std::move(peer));
  }
  if (!modems.empty()) {
    channel_.emplace(setup_.channel, std::move(modems), seed);
    channel_->RecordReceptions(true);
  }
  std::vector<std::string> outputs{kStatsChannel};
  for (const auto& p : peers_) outputs.push_back(p->acomms.channel());
  participant_.DeclareOutputs(std::move(outputs));
  participant_.OnWindow([this](const runtime::Window& w) { StartWindow(w); });
}

AcousticsNode::~AcousticsNode() = default;

Stats AcousticsNode::stats() const { return channel_ ? channel_->stats() : Stats{}; }

void AcousticsNode::StartWindow(const runtime::Window& w) {
  if (!failure_.empty()) return;
  const auto now = runtime::WallClock::now();
  for (auto& p : peers_) {
    if (p->nav) p->nav->Want(w.t1_utime, now);
  }
  waiting_ = true;
  TryProcess();
}

void AcousticsNode::TryProcess() {
  if (!waiting_ || !participant_.in_window() || !failure_.empty()) return;
  const std::int64_t t1 = participant_.window().t1_utime;
  for (const auto& p : peers_) {
    if (p->nav && !p->nav->Has(t1)) {
      participant_.SetWaitingOn(p->nav->channel());
      return;
    }
  }
  waiting_ = false;
  participant_.SetWaitingOn("");
  try {
    Process();
  } catch (const std::exception& e) {
    Fail(std::string("acoustics: ") + e.what());
  }
}

void AcousticsNode::Process() {
  const runtime::Window w = participant_.window();
  Deliveries got;
  if (channel_) {
    ApplyFaults(w.t0_utime);
    FeedChannel(w);
    if (!failure_.empty()) return;
    got = channel_->CollectUpTo(w.t1_utime);
    UpdateSoundSpeed(w);
  }
  for (auto& p : peers_) {
    if (!p->nav) continue;
    p->nav->Satisfied();
    p->nav->DropBefore(w.t1_utime + 1);
  }
  PublishDeliveries(w, got);
  if (channel_) {
    PublishStats(w.t1_utime);
    PublishFrames(w);
  }
  participant_.Finish(channel_ ? w.t1_utime + window_utime_ : -1, hash_);
}

void AcousticsNode::ApplyFaults(std::int64_t t0) {
  while (next_fault_ < setup_.faults.size() && setup_.faults[next_fault_].at_utime <= t0) {
    const runtime::FaultSpec& f = setup_.faults[next_fault_++];
    std::int32_t address = -1;
    for (const auto& p : peers_) {
      if (p->name == f.vehicle) address = p->address;
    }
    if (f.kind == "modem_off" || f.kind == "modem_on") {
      channel_->SetModemEnabled(t0, address, f.kind == "modem_on");
    } else if (f.kind == "dat_off" || f.kind == "dat_on") {
      channel_->SetDatEnabled(t0, address, f.kind == "dat_on");
    } else if (f.kind == "drop_next_frame") {
      channel_->DropNextFrame(t0, address);
    }
  }
}

void AcousticsNode::FeedChannel(const runtime::Window& w) {
  // Poses at t0 first, then every request of t0, then poses at t1: the
  // channel orders one tick's requests itself, so the result does not depend
  // on the order of this loop either.
  for (auto& p : peers_) {
    if (!p->nav) continue;
    const shoal::vehicle_nav_t& nav = *p->nav->Get(w.t1_utime);
    if (!Finite(nav.pose_t0.p_ned_m) || !Finite(nav.pose_t0.rpy_rad) || !Finite(nav.pose_t1.p_ned_m) ||
        !Finite(nav.pose_t1.rpy_rad)) {
      Fail("acoustics: " + p->nav->channel() + " stamped " + std::to_string(w.t1_utime) +
           " carries a non-finite pose");
      return;
    }
    if (p->last_pose_utime != w.t0_utime) channel_->SetPose(p->address, w.t0_utime, codec::FromWire(nav.pose_t0));
  }
  for (auto& p : peers_) {
    if (!p->nav) continue;
    const shoal::vehicle_nav_t& nav = *p->nav->Get(w.t1_utime);
    for (const shoal::acoustic_message_t& m : nav.tx) {
      Frame f = codec::FromWire(m);
      f.src_address = p->address;  // the scenario's address, whatever the message claims
      channel_->Send(w.t0_utime, std::move(f));  // oversize frames are counted (rejected_oversize)
    }
    if (nav.dat_ping_target >= 0) channel_->Ping(w.t0_utime, p->address, nav.dat_ping_target);
  }
  for (auto& p : peers_) {
    if (!p->nav) continue;
    channel_->SetPose(p->address, w.t1_utime, codec::FromWire(p->nav->Get(w.t1_utime)->pose_t1));
    p->last_pose_utime = w.t1_utime;
  }
}

void AcousticsNode::UpdateSoundSpeed(const runtime::Window& w) {
  const SoundSpeedParams& scenario = setup_.channel.sound_speed;
  if (scenario.model != SoundSpeedModel::kMackenzie) return;
  std::vector<TsSample> reported;
  for (const auto& p : peers_) {
    if (!p->nav) continue;
    const shoal::vehicle_nav_t& nav = *p->nav->Get(w.t1_utime);
    reported.push_back({nav.pose_t1.p_ned_m[2], nav.temperature_degc, nav.salinity_psu});
  }
  const SoundSpeedParams next = SoundSpeedFromVehicles(scenario, reported);
  if (!SameProfile(next, channel_->params().sound_speed)) channel_->SetSoundSpeed(next);
}

void AcousticsNode::PublishDeliveries(const runtime::Window& w, const Deliveries& got) {
  for (auto& p : peers_) {
    shoal::acoustic_delivery_t d{};
    d.utime = w.t1_utime;
    d.run_id = participant_.run_id();
    d.sender = kAcousticsNodeName;
    d.seq = w.index;
    d.vehicle = p->name;
    if (p->has_modem) {
      auto it = got.find(p->address);
      if (it != got.end()) {
        for (const ReceivedMessage& m : it->second.messages) d.rx.push_back(codec::ToWire(m));
        for (const DatFix& f : it->second.dat_fixes) d.dat.push_back(codec::ToWire(f));
      }
    }
    d.n_rx = static_cast<std::int32_t>(d.rx.size());
    d.n_dat = static_cast<std::int32_t>(d.dat.size());
    p->acomms.Publish(d);
    // The run id is not part of the state: two runs of one scenario and seed hash alike.
    d.run_id.clear();
    hash_ = world::Mix64(hash_ ^ WireHash(d));
  }
}

// A stamped stream like NAV and ACOMMS: one message at every window end, so
// the statistics of a known stamp (the run's end) can be read from the log
// and asked for again (<channel>.RESEND) if a receiver lacks it.
void AcousticsNode::PublishStats(std::int64_t utime) {
  shoal::acoustic_stats_t s = ToStatsMessage(channel_->stats().total);
  s.run_id = participant_.run_id();
  s.utime = utime;
  stats_out_.Publish(s);
}

void AcousticsNode::PublishFrames(const runtime::Window& w) {
  const std::vector<Reception> decided = channel_->TakeReceptions();
  if (decided.empty()) return;
  shoal::acoustic_frames_t f{};
  f.utime = w.t1_utime;
  f.run_id = participant_.run_id();
  f.sender = kAcousticsNodeName;
  f.seq = w.index;
  for (const Reception& r : decided) f.receptions.push_back(ToReception(r));
  f.n = static_cast<std::int32_t>(f.receptions.size());
  bus_.Publish(kFramesChannel, f);
}

void AcousticsNode::Fail(const std::string& reason) {
  if (!failure_.empty()) return;
  failure_ = reason;
  shoal::abort_t a{};
  a.utime = participant_.window().t0_utime;
  a.run_id = participant_.run_id();
  a.sender = kAcousticsNodeName;
  a.culprit = kAcousticsNodeName;
  a.last_window = participant_.window().index - 1;
  a.reason = reason;
  bus_.Publish("SHOAL_ABORT", a);
}

void AcousticsNode::Poll(runtime::WallClock::time_point now) {
  if (!failure_.empty()) return;
  participant_.Poll(now);
  for (auto& p : peers_) {
    if (p->nav) p->nav->Poll(now, kAcousticsNodeName);
  }
}

}  // namespace shoal::acoustics
