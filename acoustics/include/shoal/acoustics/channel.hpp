#pragma once
// The acoustic channel engine: modem frames and DAT pings between vehicles,
// event-exact and deterministic. Pure core: no LCM, no clock, no files.
//
// What is modelled (docs/MODEL.md, Acoustics; formulas in formulas.hpp):
//  - Propagation: a frame leaves its modem at its transmit start t_s from the
//    transmitter's position p_tx(t_s); its leading edge reaches a receiver at
//    the exact intercept with the receiver's piecewise-linear trajectory
//    (trajectory.hpp), and it has fully arrived one frame duration later
//    (preamble + 8N/R). Nothing is quantized to the tick.
//  - Range: beyond max_range_m (path length at the leading edge) the frame is
//    not heard at all (no delivery, no interference).
//  - Noise: SNR = SL - TL - NL - excess_loss; Eb/N0 = SNR + 10 log(B/R).
//    With fading, the frame's Eb/N0 at this receiver is that mean times an
//    Exp(1) draw (slow Rayleigh fading, one draw per frame and receiver).
//    PER = FrameErrorProbability(modulation, coding, fading, Eb/N0, 8N)
//    (formulas.hpp: the data frames' code, e.g. the Micro-Modem's; DAT pings
//    and replies uncoded, 1 - (1 - Pb)^bits); the frame is lost when a
//    counter-RNG uniform keyed by (seed, tx, rx, message id, send utime)
//    falls below it.
//  - Collisions: a frame occupies a receiver over [leading edge, full arrival].
//    It survives overlapping frames only if its received level beats the power
//    sum of all overlapping ones by capture_margin_db (for two frames: both are
//    lost unless one dominates by the margin). Lost frames still interfere.
//  - Half-duplex: a half-duplex modem hears nothing while it transmits.
//  - Faults: a modem (or its DAT) can be switched off and on (SetModemEnabled),
//    and the next frame a modem sends can be corrupted (DropNextFrame).
//  - Transmit queue: a modem sends one frame at a time; a request made while it
//    is transmitting starts when the current frame ends (FIFO). A DAT reply
//    whose slot finds the transducer busy is not sent.
//  - DAT: Ping() sends an interrogation frame (DatParams::ping_duration_s) from
//    the requester to the target. If the target decodes it, its transponder
//    replies turnaround_s after the ping fully arrived, with a reply frame that
//    occupies and collides like any frame. When the requester decodes the reply
//    it gets a fix: range = c (t_rx - t_tx - known fixed delays) / 2, i.e. the
//    mean of the two leg lengths, plus Gaussian noise, quantized to
//    range_resolution_m; azimuth/elevation of the arrival direction (towards the
//    target's position at reply time) in the requester's body frame FRD at the
//    reply's leading-edge arrival (azimuth + starboard, elevation + down), plus
//    noise. Otherwise a timeout fix (valid = false) at ping start + DatTimeoutS().
//    Dropout is therefore range dependent through the PER of both legs and the
//    hard range, and traffic dependent through collisions and half-duplex.
//
// Use, at every tick t (integer us): SetPose() for every modem, then either
// CollectUpTo(t) (what goes into STATE(t)) followed by Send()/Ping() for what
// COMMAND(t) asks, or the sends first and then CollectUpTo(t): frames sent at
// t arrive strictly after t, so what CollectUpTo(T) returns depends only on
// requests made before T and poses up to T, and both orders give the same
// result. Within a tick the call order of Send()/Ping() does not matter
// (requests are sorted by sender, kind, id) as long as all of one tick's
// requests come on the same side of CollectUpTo(t).
#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include "shoal/acoustics/params.hpp"
#include "shoal/acoustics/trajectory.hpp"
#include "shoal/world/modem.hpp"

namespace shoal::acoustics {

// A frame a controller asks its modem to send (acoustic_message_t as sent):
// the channel reads src_address, dst_address (-1 = broadcast), message_id and
// payload; utime and range_m are not used (the request's tick is Send's).
using Frame = world::ModemMessage;

enum class SendStatus {
  kAccepted,
  kRejectedOversize,       // payload > max_frame_bytes of the sender's modem
  kRejectedUnknownSource,  // no modem with that address
};

// A decoded frame: what the receiver gets (world::ModemMessage, the
// acoustic_message_t it is delivered as: utime = ceil(arrival_s) in us, <= the
// collecting tick; range_m = path length from the transmitter at send to the
// receiver at the leading edge), and how it got there.
struct ReceivedMessage : world::ModemMessage {
  std::int32_t rx_address{0};
  std::int64_t send_utime{0};     // the request's tick, us
  double tx_start_s{0.0};         // when the modem began transmitting (after any queueing), s
  double arrival_s{0.0};          // exact full-arrival time, s
  double snr_db{0.0};
};

// A DAT result at its requester (dat_fix_t): the reply fully arrived (valid)
// or the timeout, us; the range noisy and quantized, azimuth in (-pi, pi],
// elevation in [-pi/2, pi/2], body FRD. The requester is the Deliveries key.
using DatFix = world::DatFix;

// What became of one frame at one receiver (or of a request refused at its
// sender), for logs and viewers: Channel::TakeReceptions(). The order of the
// enumerators is the wire order of acoustic_reception_t.outcome.
enum class FrameKind : std::int8_t { kData = 0, kPing = 1, kReply = 2 };
enum class Outcome : std::int8_t {
  kDelivered = 0,
  kLostRange,
  kLostNoise,
  kLostCollision,
  kLostHalfDuplex,
  kLostModemOff,      // the receiver's modem (data) or DAT (ping, reply) was off
  kLostFault,         // corrupted by a drop_next_frame fault
  kRejectedModemOff,  // refused at the sender: its modem (or DAT, for a ping) was off
  kRejectedOversize,  // refused at the sender: longer than its modem's frame
};

struct Reception {
  std::int64_t utime{0};        // when decided: full arrival, out-of-range known, or the refused request, us
  std::int64_t send_utime{0};   // the request's tick (a reply: its ping's), us
  double tx_start_s{0.0};       // transmit start (after queueing), s
  FrameKind kind{FrameKind::kData};
  std::int32_t src_address{0};
  std::int32_t dst_address{kBroadcastAddress};
  std::int32_t rx_address{-1};  // -1 = refused at the sender
  std::int64_t message_id{0};   // data: the sender's id; ping/reply: the DAT operation
  std::int32_t size{0};         // data payload, bytes
  Outcome outcome{Outcome::kDelivered};
  double range_m{0.0};          // path length at the leading edge, m (0 = unknown)
};

struct ReceiverDeliveries {
  std::vector<ReceivedMessage> messages;  // in arrival order
  std::vector<DatFix> dat_fixes;          // in time order
};
using Deliveries = std::map<std::int32_t, ReceiverDeliveries>;  // by receiver/requester address

// Data-frame counters. Sender side: sent, bytes_sent, rejected. Receiver side
// (one count per addressed receiver: the destination, or every other modem
// for a broadcast): delivered and the loss causes, checked in this order
// (range, fault, modem off, half-duplex, collision, noise).
struct ModemStats {
  std::uint64_t frames_sent{0};
  std::uint64_t bytes_sent{0};
  std::uint64_t rejected_oversize{0};
  std::uint64_t rejected_modem_off{0};      // requests while the sender's modem was off
  std::uint64_t delivered{0};
  std::uint64_t lost_range{0};
  std::uint64_t lost_fault{0};              // the frame was corrupted by a drop_next_frame fault
  std::uint64_t lost_modem_off{0};          // the receiver's modem was off during the frame
  std::uint64_t lost_half_duplex{0};
  std::uint64_t lost_collision{0};
  std::uint64_t lost_noise{0};
  // DAT, counted at the requester (pings, fixes, timeouts) and the target (replies).
  std::uint64_t dat_pings{0};
  std::uint64_t dat_fixes{0};
  std::uint64_t dat_timeouts{0};
  std::uint64_t dat_replies{0};
  std::uint64_t dat_replies_suppressed{0};  // transducer busy at the reply slot
  ModemStats& operator+=(const ModemStats& o);
};

struct Stats {
  ModemStats total;
  std::map<std::int32_t, ModemStats> per_modem;
};

class Channel {
 public:
  // Throws std::invalid_argument on invalid params or duplicate addresses.
  Channel(ChannelParams params, std::vector<ModemParams> modems, std::uint64_t seed);
  ~Channel();
  Channel(Channel&&) noexcept;
  Channel& operator=(Channel&&) noexcept;

  // Pose of a modem's vehicle at a tick; per modem the utimes must not decrease.
  void SetPose(std::int32_t address, std::int64_t utime, const Pose& pose);
  // Requests at tick utime (>= the last collected tick).
  SendStatus Send(std::int64_t utime, Frame frame);
  SendStatus Ping(std::int64_t utime, std::int32_t src_address, std::int32_t target_address);
  // Everything that fully arrived at or before utime and was not returned before.
  // Every modem needs at least one pose; after its last pose a vehicle is held still.
  Deliveries CollectUpTo(std::int64_t utime);

  // Faults, effective from utime (>= the last collected tick; per modem in
  // time order). The data modem and the DAT transponder are separate devices
  // (as on the LRAUV). A modem that is off sends no messages (requests are
  // dropped) and hears none (lost_modem_off); its DAT still pings and
  // replies. With the DAT off, the modem still passes messages, but pings end
  // in timeouts and the transponder does not reply.
  void SetModemEnabled(std::int64_t utime, std::int32_t address, bool enabled);
  void SetDatEnabled(std::int64_t utime, std::int32_t address, bool enabled);
  // Fault: the next data frame this modem starts transmitting at or after
  // utime is corrupted. It goes on the water like any frame (it occupies the
  // transducer, interferes, blocks half-duplex reception) but no receiver
  // decodes it: each addressed receiver in range counts lost_fault. Requests
  // dropped because the modem is off do not use the fault up. Several calls
  // corrupt that many frames.
  void DropNextFrame(std::int64_t utime, std::int32_t address);
  // A new sound-speed field (e.g. a T/S profile from the environment server)
  // for frames that start transmitting after the last collected tick; frames
  // already on the water keep the field they left with. Throws
  // std::invalid_argument when invalid.
  void SetSoundSpeed(const SoundSpeedParams& sound_speed);

  Stats stats() const;
  // Per-reception outcomes (off by default: nobody drains them otherwise).
  // With recording on, every outcome counted in stats() for data frames, and
  // every ping/reply outcome at its addressee, is kept until taken, in the
  // order decided.
  void RecordReceptions(bool on);
  std::vector<Reception> TakeReceptions();
  // Earliest sim time at which something may next be delivered (conservative:
  // the tick after the last collection while a wavefront is still travelling;
  // INT64_MAX when the channel is idle).
  std::int64_t NextEventUtime() const;
  // Worst-case ping-to-reply time: ping + turnaround + reply durations +
  // 2 max_range / c_min + timeout_margin_s.
  double DatTimeoutS() const;

  const ChannelParams& params() const;
  const std::vector<ModemParams>& modems() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace shoal::acoustics
