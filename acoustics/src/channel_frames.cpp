// Frames on the water (channel_internal.hpp): transmissions, where each
// wavefront meets each receiver, and how each reception resolves.
#include "channel_internal.hpp"

namespace shoal::acoustics {

void Channel::Impl::Release(std::uint64_t arrival_id) {
  auto it = arrivals.find(arrival_id);
  auto tx = txs.find(it->second.tx);
  if (--tx->second.refs == 0) txs.erase(tx);
  arrivals.erase(it);
}

// Keeps an outcome for TakeReceptions() when recording is on.
void Channel::Impl::Note(const Transmission& tx, std::int32_t rx_address, std::int64_t utime, Outcome outcome, double range_m) {
  if (!record) return;
  Reception r;
  r.utime = utime;
  r.send_utime = tx.send_utime;
  r.tx_start_s = tx.t_start_s;
  r.kind = static_cast<FrameKind>(tx.kind);
  r.src_address = tx.src;
  r.dst_address = tx.dst;
  r.rx_address = rx_address;
  r.message_id = tx.message_id;
  r.size = static_cast<std::int32_t>(tx.payload.size());
  r.outcome = outcome;
  r.range_m = range_m;
  receptions.push_back(std::move(r));
}

// known_range_m: the path length when the intercept was found (0: the
// wavefront is known to be out of range before reaching the receiver).
void Channel::Impl::LostToRange(std::uint64_t arrival_id, double known_range_m, double decided_s) {
  const Arrival& a = arrivals.at(arrival_id);
  const Transmission& tx = txs.at(a.tx);
  const std::int32_t rx_address = modems[a.rx].params.address;
  const bool addressed = tx.kind == Kind::kData ? Addressed(tx, a.rx) : tx.dst == rx_address;
  if (tx.kind == Kind::kData && addressed) ++modems[a.rx].stats.lost_range;
  if (addressed) {
    Note(tx, rx_address, std::min(CeilUtime(decided_s), last_collected_candidate), Outcome::kLostRange,
         known_range_m);
  }
  Release(arrival_id);
}

// Returns true when the arrival is decided for now (solved or lost), false
// while its wavefront has not reached the receiver by the horizon.
bool Channel::Impl::TrySolve(std::uint64_t arrival_id) {
  Arrival& a = arrivals.at(arrival_id);
  const Transmission& tx = txs.at(a.tx);
  ModemState& rx = modems[a.rx];
  const auto t = rx.trajectory.Intercept(tx.p_tx, tx.t_start_s, a.searched_to_s, horizon_s, *tx.sound);
  if (!t) {
    a.searched_to_s = horizon_s;
    // The intercept is later than the horizon, so its path is longer than c_min * elapsed.
    if (tx.sound->MinMps() * (horizon_s - tx.t_start_s) > params.max_range_m) {
      LostToRange(arrival_id, 0.0, horizon_s);
      return true;
    }
    return false;
  }
  a.t_first_s = *t;
  a.p_rx = rx.trajectory.PositionAt(*t);
  a.q_rx = rx.trajectory.AttitudeAt(*t);
  a.range_m = (a.p_rx - tx.p_tx).norm();
  if (a.range_m > params.max_range_m) {
    LostToRange(arrival_id, a.range_m, a.t_first_s);
    return true;
  }
  const ModemParams& txm = modems[tx.modem].params;
  a.t_full_s = a.t_first_s + tx.duration_s;
  a.rl_db = txm.source_level_db - TransmissionLossDb(a.range_m, txm.center_frequency_khz, params.spreading_k) -
            params.excess_loss_db;
  rx.heard.push_back({a.t_first_s, a.t_full_s, a.rl_db, arrival_id});
  events.push({a.t_full_s, EventType::kCompletion, rx.params.address, a.tx, arrival_id});
  return true;
}

void Channel::Impl::StartTransmission(Transmission tx) {
  ModemState& m = modems[tx.modem];
  m.busy_until_s = tx.t_start_s + tx.duration_s;
  m.busy.push_back({tx.t_start_s, m.busy_until_s});
  tx.p_tx = m.trajectory.PositionAt(tx.t_start_s);
  tx.sound = sound;
  const std::uint64_t id = next_tx++;
  std::vector<std::uint64_t> created;
  for (std::size_t j = 0; j < modems.size(); ++j) {
    if (j == tx.modem) continue;
    const std::uint64_t aid = next_arrival++;
    Arrival a;
    a.tx = id;
    a.rx = j;
    a.searched_to_s = tx.t_start_s;
    arrivals.emplace(aid, a);
    created.push_back(aid);
  }
  tx.refs = static_cast<int>(created.size());
  if (created.empty()) return;
  txs.emplace(id, std::move(tx));
  for (std::uint64_t aid : created) {
    if (!TrySolve(aid)) unsolved.push_back(aid);
  }
}

void Channel::Impl::OnRequest(const Event& e) {
  auto it = requests.find(e.ref);
  Request& r = it->second;
  const std::size_t mi = index_of.at(r.src);
  ModemState& m = modems[mi];
  if (m.busy_until_s > e.t_s) {  // FIFO behind the frame on air
    events.push({m.busy_until_s, EventType::kRequest, e.k1, e.k2, e.ref});
    return;
  }
  // The data modem and the DAT transponder are separate devices: a ping
  // needs only the DAT, a message only the modem.
  if (r.kind == Kind::kPing ? !m.dat_on.OnAt(e.t_s) : !m.modem_on.OnAt(e.t_s)) {
    // Nothing goes on the water. A ping still ends in a timeout fix, so the
    // controller sees the same outcome as an unanswered ping.
    if (record) {
      Transmission refused;
      refused.kind = r.kind;
      refused.src = r.src;
      refused.dst = r.dst;
      refused.message_id = r.kind == Kind::kData ? r.message_id : static_cast<std::int64_t>(r.op);
      refused.payload = r.payload;
      refused.send_utime = r.utime;
      refused.t_start_s = e.t_s;
      Note(refused, -1, CeilUtime(e.t_s), Outcome::kRejectedModemOff, 0.0);
    }
    if (r.kind == Kind::kData) {
      ++m.stats.rejected_modem_off;
    } else {
      events.push({e.t_s + dat_timeout_s, EventType::kTimeout, r.src, r.op, r.op});
    }
    requests.erase(it);
    return;
  }
  Transmission tx;
  tx.kind = r.kind;
  tx.modem = mi;
  tx.src = r.src;
  tx.dst = r.dst;
  tx.send_utime = r.utime;
  tx.t_start_s = e.t_s;
  if (r.kind == Kind::kData) {
    tx.message_id = r.message_id;
    const auto n = static_cast<std::int64_t>(r.payload.size());
    tx.duration_s = FrameDurationS(m.params, n);
    tx.bits = 8 * std::max(n, m.params.min_frame_bytes);
    if (!m.drops_from_s.empty() && m.drops_from_s.front() <= e.t_s + kDueEpsilonS) {
      tx.corrupted = true;
      m.drops_from_s.pop_front();
    }
    ++m.stats.frames_sent;
    m.stats.bytes_sent += r.payload.size();
    tx.payload = std::move(r.payload);
  } else {
    tx.message_id = static_cast<std::int64_t>(r.op);
    tx.duration_s = params.dat.ping_duration_s;
    tx.bits = params.dat.frame_bits;
    ++m.stats.dat_pings;
    events.push({e.t_s + dat_timeout_s, EventType::kTimeout, r.src, r.op, r.op});
  }
  requests.erase(it);
  StartTransmission(std::move(tx));
}

Channel::Impl::Fate Channel::Impl::Decide(std::uint64_t arrival_id, const Arrival& a, const Transmission& tx, double* snr_db) const {
  const ModemState& rx = modems[a.rx];
  const ModemParams& txm = modems[tx.modem].params;
  *snr_db = a.rl_db - modems[tx.modem].noise_level_db;
  if (tx.corrupted) return Fate::kFault;
  // Messages need the receiver's modem, pings and replies its DAT.
  const auto& device_on = tx.kind == Kind::kData ? rx.modem_on : rx.dat_on;
  if (device_on.OffDuring(a.t_first_s, a.t_full_s)) return Fate::kModemOff;
  if (rx.params.half_duplex) {
    for (const Busy& b : rx.busy) {
      if (Overlap(a.t_first_s, a.t_full_s, b.start_s, b.end_s)) return Fate::kHalfDuplex;
    }
  }
  double interference = 0.0;
  for (const Heard& h : rx.heard) {
    if (h.arrival != arrival_id && Overlap(a.t_first_s, a.t_full_s, h.t_first_s, h.t_full_s)) {
      interference += DbToLinear(h.rl_db);
    }
  }
  if (interference > 0.0 && a.rl_db - 10.0 * std::log10(interference) < params.capture_margin_db) {
    return Fate::kCollision;
  }
  const double ebn0 = EbN0Db(*snr_db, txm.bandwidth_khz * 1000.0, txm.bitrate_bps);
  const world::CounterRng rng(seed, per_node, PairKey(tx.src, rx.params.address));
  const std::uint64_t index = world::Mix64(static_cast<std::uint64_t>(tx.message_id)) ^
                              (static_cast<std::uint64_t>(tx.kind) << 62);
  double gamma = DbToLinear(ebn0);
  // Slow fading: this frame's power at this receiver is its mean times Exp(1).
  if (params.fading) gamma *= -std::log1p(-rng.Uniform(tx.send_utime, index ^ kFadeDrawSalt));
  // Data frames carry the modem's code; DAT pings and replies are detected bit by bit.
  const Coding coding = tx.kind == Kind::kData ? txm.coding : Coding::kNone;
  const double per = FrameErrorProbability(txm.modulation, coding, params.fading, gamma, tx.bits);
  if (rng.Uniform(tx.send_utime, index) < per) return Fate::kNoise;
  return Fate::kDecoded;
}

void Channel::Impl::OnCompletion(const Event& e) {
  const std::uint64_t aid = e.ref;
  const Arrival& a = arrivals.at(aid);
  const Transmission& tx = txs.at(a.tx);
  ModemState& rx = modems[a.rx];
  // Only the addressed receivers decode; elsewhere the frame was interference only.
  const bool relevant = tx.kind == Kind::kData ? Addressed(tx, a.rx) : tx.dst == rx.params.address;
  if (!relevant) {
    Release(aid);
    return;
  }
  double snr_db = 0.0;
  const Fate fate = Decide(aid, a, tx, &snr_db);
  Note(tx, rx.params.address, std::min(CeilUtime(a.t_full_s), last_collected_candidate), ToOutcome(fate), a.range_m);
  if (tx.kind == Kind::kData) {
    {
      switch (fate) {
        case Fate::kFault: ++rx.stats.lost_fault; break;
        case Fate::kModemOff: ++rx.stats.lost_modem_off; break;
        case Fate::kHalfDuplex: ++rx.stats.lost_half_duplex; break;
        case Fate::kCollision: ++rx.stats.lost_collision; break;
        case Fate::kNoise: ++rx.stats.lost_noise; break;
        case Fate::kDecoded: {
          ++rx.stats.delivered;
          ReceivedMessage msg;
          msg.rx_address = rx.params.address;
          msg.src_address = tx.src;
          msg.dst_address = tx.dst;
          msg.message_id = tx.message_id;
          msg.payload = tx.payload;
          msg.send_utime = tx.send_utime;
          msg.tx_start_s = tx.t_start_s;
          msg.arrival_s = a.t_full_s;
          msg.utime = std::min(CeilUtime(a.t_full_s), last_collected_candidate);
          msg.range_m = a.range_m;
          msg.snr_db = snr_db;
          out[msg.rx_address].messages.push_back(std::move(msg));
          break;
        }
      }
    }
  } else if (fate == Fate::kDecoded) {
    const auto op_id = static_cast<std::uint64_t>(tx.message_id);
    auto it = ops.find(op_id);
    if (tx.kind == Kind::kPing) {
      // The transponder answers whether or not the requester still waits.
      if (it != ops.end()) {
        it->second.leg1_m = a.range_m;
        ++it->second.replies_pending;
        events.push({a.t_full_s + params.dat.turnaround_s, EventType::kReplyStart, rx.params.address, op_id, op_id});
      }
    } else if (it != ops.end() && it->second.open) {
      Fix(it->second, op_id, a, tx);
      MaybeErase(op_id);
    }
  }
  Release(aid);
}

}  // namespace shoal::acoustics
