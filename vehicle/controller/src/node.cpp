#include "shoal/controller/node.hpp"

#include <shoal/abort_t.hpp>
#include <shoal/run_end_t.hpp>

#include "shoal/codec/acoustic.hpp"
#include "shoal/codec/vehicle_state.hpp"

namespace shoal::controller {

Input ToInput(const shoal::vehicle_state_t& s) {
  Input in;
  codec::SensorsFromWire(s, &in);
  in.window_us = s.window_us;
  in.modem_address = s.modem_address;
  for (const auto& m : s.rx) in.rx.push_back(codec::FromWire(m));
  for (const auto& d : s.dat) in.dat.push_back(codec::FromWire(d));
  return in;
}

shoal::vehicle_command_t ToCommand(const Output& o, const std::string& run_id, const std::string& sender,
                                   std::int64_t seq, double vbs_neutral_m3) {
  shoal::vehicle_command_t c{};
  c.utime = o.utime;
  c.run_id = run_id;
  c.sender = sender;
  c.seq = seq;
  c.prop_omega_radps = o.prop_omega_radps;
  c.rudder_rad = o.rudder_rad;
  c.elevator_rad = o.elevator_rad;
  c.mass_position_m = o.mass_position_m;
  c.vbs_delta_m3 = o.vbs_volume_m3 - vbs_neutral_m3;
  c.drop_weight = o.drop_weight;
  for (ModemMessage m : o.tx) {
    m.utime = o.utime;
    m.src_address = -1;  // filled by the vehicle
    m.range_m = 0.0;
    c.tx.push_back(codec::ToWire(m));
  }
  c.n_tx = static_cast<std::int32_t>(c.tx.size());
  c.dat_ping_target = o.dat_ping_target;
  c.events = o.events;
  c.n_events = static_cast<std::int32_t>(c.events.size());
  return c;
}

ControllerNode::ControllerNode(runtime::Bus& bus, std::string vehicle, ControllerConfig config,
                               const world::Geodetic& origin, std::string run_id)
    : bus_(bus),
      vehicle_(std::move(vehicle)),
      sender_(vehicle_ + ".controller"),
      command_channel_(CommandChannel(vehicle_)),
      run_id_(std::move(run_id)),
      core_(std::move(config), origin) {
  bus_.Subscribe<shoal::vehicle_state_t>(StateChannel(vehicle_),
                                         [this](const shoal::vehicle_state_t& s, const std::string&) { HandleState(s); });
  bus_.Subscribe<shoal::run_end_t>("SHOAL_RUN_END", [this](const shoal::run_end_t& e, const std::string&) {
    HandleEnd(e.run_id, e.aborted, e.reason);
  });
  bus_.Subscribe<shoal::abort_t>("SHOAL_ABORT", [this](const shoal::abort_t& a, const std::string&) {
    HandleEnd(a.run_id, true, a.reason);
  });
}

void ControllerNode::HandleEnd(const std::string& run_id, bool aborted, const std::string& reason) {
  if (run_id_.empty() || run_id != run_id_ || ended_) return;
  ended_ = true;
  aborted_ = aborted;
  end_reason_ = reason;
}

void ControllerNode::HandleState(const shoal::vehicle_state_t& s) {
  if (ended_) return;
  if (run_id_.empty()) run_id_ = s.run_id;
  if (s.run_id != run_id_) return;  // another run on the same bus
  if (const auto* sent = sent_.Find(s.utime)) {
    ++repeats_;
    bus_.Publish(command_channel_, *sent);
    return;
  }
  const std::optional<Output> out = core_.Step(ToInput(s));
  if (!out) {
    ++stale_;
    return;
  }
  const shoal::vehicle_command_t cmd = ToCommand(*out, run_id_, sender_, ++seq_, core_.config().gains.vbs_neutral_m3);
  sent_.Put(s.utime, cmd);
  bus_.Publish(command_channel_, cmd);
  if (on_event_) {
    for (const auto& e : out->events) on_event_(out->utime, vehicle_, e);
  }
}

}  // namespace shoal::controller
