#include "shoal/launcher/lanes.hpp"

#include <algorithm>
#include <chrono>
#include <map>
#include <thread>

namespace shoal::launcher {
using runtime::WallClock;

namespace {

// A lane with nothing to do spins this long before it sleeps: within a
// window the other lanes answer in microseconds (a GRANT, a DONE), and a
// futex wake-up costs more than the answer (docs/ARCHITECTURE.md).
constexpr auto kSpin = std::chrono::microseconds(50);
// Longest sleep, so that a stop or a signal is seen without traffic.
constexpr auto kMaxSleep = std::chrono::milliseconds(20);
// Lane 0's servers (orchestrator, acoustic channel) work between the
// vehicles' windows, on the critical path (the DONEs, the NAVs, then the
// GRANT, the ACOMMS), so they hardly overlap the vehicles' physics: only the
// recorder does. They count as half a vehicle: an odd vehicle goes elsewhere.
constexpr double kServerLoad = 0.5;
// Dispatch passes after the run ended (the run end, the answers to it).
constexpr int kSettlePasses = 16;

void Relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#else
  std::this_thread::yield();
#endif
}

// The groups of `specs` in order of first appearance; "" is no group.
std::map<std::string, int> GroupIndex(const std::vector<NodeSpec>& specs) {
  std::map<std::string, int> index;
  for (const auto& s : specs) {
    if (!s.lane_group.empty() && !index.count(s.lane_group)) {
      const int next = static_cast<int>(index.size());
      index[s.lane_group] = next;
    }
  }
  return index;
}

}  // namespace

int LaneCount(int requested, const std::vector<NodeSpec>& specs) {
  // Default one thread: on the 2-core machine this was measured on, two
  // lanes were slower than one (fleet of 8: 0.56-1.2x; docs/BENCHMARKS.md),
  // so more threads are opt-in (--threads N) until they pay.
  const int want = requested > 0 ? requested : 1;
  const int groups = static_cast<int>(GroupIndex(specs).size());
  return std::max(1, std::min(want, groups + 1));  // lane 0 has the orchestrator even without a group
}

std::vector<int> AssignLanes(int lanes, const std::vector<NodeSpec>& specs) {
  const auto index = GroupIndex(specs);
  // Each group to the least loaded lane (ties: the higher lane), lane 0
  // starting with its servers' load.
  std::vector<int> lane_of_group(index.size(), 0);
  std::vector<double> load(static_cast<std::size_t>(std::max(lanes, 1)), 0.0);
  load[0] = kServerLoad;
  for (std::size_t g = 0; g < lane_of_group.size(); ++g) {
    std::size_t best = load.size() - 1;
    for (std::size_t l = load.size(); l-- > 0;) {
      if (load[l] < load[best]) best = l;
    }
    lane_of_group[g] = static_cast<int>(best);
    load[best] += 1.0;
  }
  std::vector<int> out;
  for (const auto& s : specs) {
    out.push_back(s.lane_group.empty() ? 0 : lane_of_group[static_cast<std::size_t>(index.at(s.lane_group))]);
  }
  return out;
}

Lanes::Lanes(int count, const runtime::BusConfig& bus) {
  for (int i = 0; i < std::max(count, 1); ++i) lanes_.push_back(std::make_unique<Lane>(bus));
  if (lanes_.size() < 2) return;  // one lane: its bus is the run's only bus, nothing to forward
  for (auto& lane : lanes_) {
    Lane* l = lane.get();
    l->bus.SubscribeRaw(".*", [l](const lcm::ReceiveBuffer& rb, const std::string& channel) {
      if (l->inbound_queued > 0) {  // from the inbox: every other lane has it already
        --l->inbound_queued;
        return;
      }
      const auto* b = static_cast<const std::uint8_t*>(rb.data);
      l->outbound.push_back(std::make_shared<const Message>(Message{channel, {b, b + rb.data_size}}));
    });
  }
}

Lanes::~Lanes() = default;

runtime::Bus& Lanes::bus(int lane) { return lanes_.at(static_cast<std::size_t>(lane))->bus; }

void Lanes::Add(int lane, std::unique_ptr<EmbeddedNode> node) {
  lanes_.at(static_cast<std::size_t>(lane))->nodes.push_back(std::move(node));
}

// Dispatches what the lane's nodes published since (their polls), so that
// the queue is empty, then publishes the inbox on the lane's bus and
// dispatches that: the forwarder counts on the inbox being at the front.
bool Lanes::Dispatch(Lane& lane, int index) {
  bool any = false;
  while (lane.bus.HandleOnce(0) > 0) any = true;
  if (lane.has_mail.load(std::memory_order_acquire)) {
    {
      std::lock_guard<std::mutex> lk(lane.mu);
      lane.taken.swap(lane.inbox);
      lane.has_mail.store(false, std::memory_order_relaxed);
    }
    for (const auto& m : lane.taken) {
      lane.bus.PublishRaw(m->channel, m->bytes.data(), static_cast<unsigned>(m->bytes.size()));
    }
    lane.inbound_queued += static_cast<long>(lane.taken.size());
    lane.taken.clear();
    any = true;
  }
  while (lane.bus.HandleOnce(0) > 0) any = true;
  if (!lane.outbound.empty()) Deliver(lane, index);
  return any;
}

void Lanes::Deliver(Lane& from, int index) {
  forwarded_.fetch_add(static_cast<long>(from.outbound.size()), std::memory_order_relaxed);
  for (int j = 0; j < count(); ++j) {
    if (j == index) continue;
    Lane& to = *lanes_[static_cast<std::size_t>(j)];
    bool wake = false;
    {
      std::lock_guard<std::mutex> lk(to.mu);
      to.inbox.insert(to.inbox.end(), from.outbound.begin(), from.outbound.end());
      to.has_mail.store(true, std::memory_order_release);
      wake = to.sleeping;
    }
    if (wake) to.cv.notify_one();
  }
  from.outbound.clear();
}

bool Lanes::Turn(Lane& lane, int index, const std::function<void(WallClock::time_point)>* poll) {
  lane.bus.TakeWake();  // the timers are asked for again by this turn's polls
  bool work = Dispatch(lane, index);
  const auto now = WallClock::now();
  for (auto& n : lane.nodes) n->Poll(now);
  if (poll) (*poll)(now);
  work = Dispatch(lane, index) || work;
  return work;
}

void Lanes::Wait(Lane& lane) {
  const auto spin_end = WallClock::now() + kSpin;
  while (count() > 1 && WallClock::now() < spin_end) {
    if (lane.has_mail.load(std::memory_order_acquire) || stop_.load(std::memory_order_relaxed)) return;
    for (int i = 0; i < 16; ++i) Relax();
    // On a busy machine the lane it waits for may need this core: a yield
    // gives it (and returns at once when nothing else is runnable).
    std::this_thread::yield();
  }
  const auto deadline = std::min(lane.bus.TakeWake(), WallClock::now() + kMaxSleep);
  std::unique_lock<std::mutex> lk(lane.mu);
  lane.sleeping = true;
  lane.cv.wait_until(lk, deadline, [&] { return !lane.inbox.empty() || stop_.load(); });
  lane.sleeping = false;
}

void Lanes::Fail(std::exception_ptr e) {
  {
    std::lock_guard<std::mutex> lk(fail_mu_);
    if (!failure_) failure_ = e;
  }
  stop_.store(true);
  for (auto& l : lanes_) {
    std::lock_guard<std::mutex> lk(l->mu);
    l->cv.notify_all();
  }
}

void Lanes::Settle(Lane& lane, int index) {
  for (int i = 0; i < kSettlePasses && Dispatch(lane, index); ++i) {
  }
}

void Lanes::Work(int index) {
  Lane& lane = *lanes_[static_cast<std::size_t>(index)];
  try {
    while (!stop_.load(std::memory_order_acquire)) {
      if (!Turn(lane, index, nullptr)) Wait(lane);
    }
    Settle(lane, index);
  } catch (...) {
    Fail(std::current_exception());
  }
}

void Lanes::Run(const std::function<void(WallClock::time_point)>& poll, const std::function<bool()>& done) {
  std::vector<std::thread> threads;
  for (int i = 1; i < count(); ++i) threads.emplace_back([this, i] { Work(i); });
  Lane& lane = *lanes_[0];
  try {
    while (!done() && !stop_.load(std::memory_order_acquire)) {
      if (!Turn(lane, 0, &poll) && !done()) Wait(lane);
    }
    Dispatch(lane, 0);  // hands the run end to the other lanes
  } catch (...) {
    Fail(std::current_exception());
  }
  stop_.store(true);
  for (auto& l : lanes_) {
    std::lock_guard<std::mutex> lk(l->mu);
    l->cv.notify_all();
  }
  for (auto& t : threads) t.join();
  if (!failure_) Settle(lane, 0);  // what the other lanes answered to the run end
  if (failure_) std::rethrow_exception(failure_);
}

}  // namespace shoal::launcher
