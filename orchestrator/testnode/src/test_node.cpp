#include "shoal/testnode/test_node.hpp"

#include <cstdlib>

#include "shoal/world/random.hpp"

namespace shoal::testnode {

TestNode::TestNode(Bus& bus, std::string name, std::string run_id, std::vector<std::string> peers,
                   std::uint64_t seed, std::int64_t work_us, ProtocolTiming timing,
                   bool publish_value)
    : participant_(bus, name, "test", run_id, timing),
      value_(world::Mix64(seed ^ world::HashName(name))),
      work_us_(work_us),
      out_(bus, "TEST." + name, run_id, &participant_),
      publish_value_(publish_value) {
  for (const auto& p : peers) {
    peers_.push_back(std::make_unique<Inbox<shoal::test_value_t>>(
        bus, "TEST." + p, run_id, &participant_.stats(), [this] { TryFinish(); }, timing));
  }
  participant_.DeclareOutputs({out_.channel()});
  participant_.OnWindow([this](const Window& w) { StartWindow(w); });
}

void TestNode::StartWindow(const Window& w) {
  if (exit_after_ >= 0 && participant_.stats().windows > exit_after_) std::_Exit(9);
  shoal::test_value_t v{};
  v.utime = w.t0_utime;
  v.run_id = participant_.run_id();
  v.sender = participant_.name();
  v.seq = w.index;
  v.value = static_cast<std::int64_t>(value_);
  if (publish_value_) out_.Publish(v);
  const auto now = WallClock::now();
  for (auto& in : peers_) in->Want(w.t0_utime, now);
  waiting_ = true;
  TryFinish();
}

void TestNode::TryFinish() {
  if (!waiting_ || !participant_.in_window()) return;
  const auto t0 = participant_.window().t0_utime;
  for (auto& in : peers_) {
    if (!in->Has(t0)) {
      participant_.SetWaitingOn(in->channel());
      return;
    }
  }
  // Mix in peers' values in a fixed (declaration) order: arrival order never matters.
  std::uint64_t h = world::Mix64(value_ ^ static_cast<std::uint64_t>(t0));
  for (auto& in : peers_) {
    h = world::Mix64(h ^ static_cast<std::uint64_t>(in->Get(t0)->value));
    in->Satisfied();
    in->DropBefore(t0);
  }
  value_ = h;
  waiting_ = false;
  if (work_us_ > 0) {  // busy work standing in for physics (wall time only)
    const auto until = WallClock::now() + std::chrono::microseconds(work_us_);
    while (WallClock::now() < until) {
    }
  }
  participant_.Finish(-1, value_);
}

void TestNode::Poll(WallClock::time_point now) {
  participant_.Poll(now);
  for (auto& in : peers_) in->Poll(now, participant_.name());
}

}  // namespace shoal::testnode
