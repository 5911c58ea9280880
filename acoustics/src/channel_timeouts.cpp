// The DAT timeout (channel_internal.hpp): how long a requester waits, and
// the invalid fix of an op that ends unanswered.
#include "channel_internal.hpp"

namespace shoal::acoustics {

void Channel::Impl::UpdateTimeout() {
  dat_timeout_s = params.dat.ping_duration_s + params.dat.turnaround_s + params.dat.reply_duration_s +
                  2.0 * params.max_range_m / sound->MinMps() + params.dat.timeout_margin_s;
}

void Channel::Impl::OnTimeout(const Event& e) {
  auto it = ops.find(e.ref);
  if (it == ops.end() || !it->second.open) return;
  DatOp& op = it->second;
  op.open = false;
  ModemState& req = modems[op.requester];
  ++req.stats.dat_timeouts;
  DatFix fix;
  fix.target_address = op.target;
  fix.ping_utime = op.ping_utime;
  fix.utime = std::min(CeilUtime(e.t_s), last_collected_candidate);
  fix.valid = false;
  out[req.params.address].dat_fixes.push_back(fix);
  MaybeErase(e.ref);
}

}  // namespace shoal::acoustics
