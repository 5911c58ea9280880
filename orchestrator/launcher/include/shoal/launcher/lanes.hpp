#pragma once
// Embedded runs on every core (docs/ARCHITECTURE.md, "Embedded runs on every
// core"). An embedded run's nodes are split into lanes, one thread each.
// A lane owns an in-process bus (runtime::Bus, the direct queue) and the
// nodes built on it; the lanes are joined by a switchboard that copies every
// message published on one lane to the inbox of every other lane, so each
// bus sees the whole run's traffic, as one shared bus would.
//
// Results do not depend on the number of lanes: a lane is to the run what a
// process is to a distributed run, and the time protocol makes a run's
// results independent of placement and delivery order (docs/PROTOCOL.md).
//
// A lane's turn: take the inbox and publish it on the lane's bus (into an
// empty queue), dispatch the queue, poll the nodes, dispatch again, hand
// what the lane's nodes published to the switchboard. Its bus has one
// subscription of its own (".*", the forwarder): it sees every message the
// queue dispatches, and tells the lane's own messages (forwarded) from the
// inbox's (not forwarded, else they would circle) by position, because the
// queue is FIFO and the inbox is published only into an empty queue.
#include <atomic>
#include <condition_variable>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "shoal/launcher/nodes.hpp"
#include "shoal/runtime/bus.hpp"

namespace shoal::launcher {

// The threads of an embedded run: `requested` (0 = one per core), at most
// one per group of nodes that may run apart (lane groups, NodeSpec).
int LaneCount(int requested, const std::vector<NodeSpec>& specs);

// The lane of each spec, in order: lane 0 holds the nodes of no group (the
// servers: environment, acoustics) beside the orchestrator and the
// recorder; each group (a vehicle and its controller) goes whole to the
// least loaded lane, lane 0 counting its servers as half a group.
std::vector<int> AssignLanes(int lanes, const std::vector<NodeSpec>& specs);

class Lanes {
 public:
  Lanes(int count, const runtime::BusConfig& bus);
  ~Lanes();
  Lanes(const Lanes&) = delete;
  Lanes& operator=(const Lanes&) = delete;

  int count() const { return static_cast<int>(lanes_.size()); }
  runtime::Bus& bus(int lane);
  void Add(int lane, std::unique_ptr<EmbeddedNode> node);

  // Runs lanes 1.. on their own threads and lane 0 on the caller's until
  // done() (asked on lane 0, after its extra `poll`); then lets every lane
  // dispatch what is left (the run end) and joins the threads. An exception
  // on any lane stops them all and is rethrown here.
  void Run(const std::function<void(runtime::WallClock::time_point)>& poll, const std::function<bool()>& done);

  // Messages the switchboard carried between lanes (a lane's own included once).
  long forwarded() const { return forwarded_.load(); }

 private:
  struct Message {
    std::string channel;
    std::vector<std::uint8_t> bytes;
  };
  using Shared = std::shared_ptr<const Message>;
  struct Lane {
    explicit Lane(const runtime::BusConfig& c) : bus(c) {}
    runtime::Bus bus;
    std::vector<std::unique_ptr<EmbeddedNode>> nodes;
    // Inbox: filled by other lanes, taken whole by this one.
    std::mutex mu;
    std::condition_variable cv;
    std::vector<Shared> inbox;
    std::atomic<bool> has_mail{false};
    bool sleeping{false};  // under mu
    // This lane's thread only.
    std::vector<Shared> taken;
    std::vector<Shared> outbound;
    long inbound_queued{0};  // inbox messages still ahead in the bus's queue
  };

  bool Turn(Lane& lane, int index, const std::function<void(runtime::WallClock::time_point)>* poll);
  bool Dispatch(Lane& lane, int index);
  void Settle(Lane& lane, int index);
  void Deliver(Lane& from, int index);
  void Wait(Lane& lane);
  void Work(int index);
  void Fail(std::exception_ptr e);

  std::vector<std::unique_ptr<Lane>> lanes_;
  std::atomic<bool> stop_{false};
  std::atomic<long> forwarded_{0};
  std::mutex fail_mu_;
  std::exception_ptr failure_;
};

}  // namespace shoal::launcher
