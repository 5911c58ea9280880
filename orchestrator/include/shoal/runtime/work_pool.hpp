#pragma once
// Work that the nodes of an embedded run hand off while the bus dispatches,
// run on every core, and finished in the order it was handed off.
//
// A node whose window work needs nothing but its own state (a vehicle
// integrating its substeps) submits it instead of doing it in its handler.
// The workers start on an item as soon as it is submitted, while this
// thread goes on dispatching the other nodes' messages. When the queue is
// empty the loop calls Step(): it runs the next item's `finish` if that
// item's work is done, else takes an item no one has started, else waits
// for the next item's work; a finish that published is then dispatched
// before the next Step. So the finishes run one at a time, in submission
// order, each followed by what its messages cause, whichever thread ran the
// work and however long it took: what the nodes publish is in the same
// order at any thread count, and the acoustics and the orchestrator handle
// the first vehicles' NAVs and DONEs while the last vehicles integrate
// (docs/ARCHITECTURE.md, "Embedded runs on every core"). Run() does every
// step of the items submitted so far without dispatching in between.
//
// Items must touch only their own node's state and never the bus; `finish`
// may publish; the node must not touch what its item writes until its
// finish, and while its item runs its handlers touch only its protocol state.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <deque>
#include <exception>
#include <thread>
#include <vector>

namespace shoal::runtime {

class WorkPool {
 public:
  // threads >= 1: the calling thread plus threads - 1 workers.
  explicit WorkPool(int threads);
  ~WorkPool();
  WorkPool(const WorkPool&) = delete;
  WorkPool& operator=(const WorkPool&) = delete;

  int threads() const { return static_cast<int>(workers_.size()) + 1; }

  // Everything below is called from the loop's thread only (handlers and
  // finishes included).
  void Submit(std::function<void()> work, std::function<void()> finish);
  // Items submitted and not finished yet.
  bool pending() const { return finished_ < items_.size(); }
  // One step (above): false when nothing is pending. An item that threw has
  // its exception rethrown here, in its turn, instead of its finish.
  bool Step();
  // Steps until every item submitted before the call is finished (a finish
  // may submit again: that item waits for the next Run or Step).
  void Run();

  // Items finished so far, and batches (from the queue's last empty state
  // to its next) in which a worker ran an item.
  long items_run() const { return items_run_; }
  long parallel_batches() const { return parallel_batches_; }

 private:
  struct Item {
    Item(std::function<void()> w, std::function<void()> f) : work(std::move(w)), finish(std::move(f)) {}
    std::function<void()> work;
    std::function<void()> finish;
    std::exception_ptr error;        // what `work` threw (rethrown in its turn)
    std::atomic<bool> done{false};   // its work has run (and what it wrote is visible once read true)
    bool taken{false};               // under mu_: a thread has started its work
  };
  void Worker();
  static void RunWork(Item& it);
  // An item not taken yet, or nullptr: the first (workers), or the last
  // (this thread, which also runs the finishes, in order: the workers keep
  // to the front, so the next finish's item is done soonest).
  Item* Take(bool from_back);
  // The next finish, if its item's work is done.
  bool FinishNext();
  // Runs an item nobody has taken, on this thread.
  bool HelpOne();
  // Waits for the work of the next item to finish (taken by a worker).
  void WaitNext();
  // Under mu_: forgets the batch (every item finished, or dropped after an error).
  void EndBatch();

  // Items of the current batch, in submission order. A deque: items keep
  // their place as more come; only this thread adds, and it clears the
  // batch once every finish has run.
  std::deque<Item> items_;
  std::size_t next_{0};        // under mu_: the items before it are taken
  std::size_t finished_{0};    // this thread: the next item to finish
  std::mutex mu_;
  std::condition_variable wake_;
  std::atomic<std::uint64_t> submitted_{0};  // Submit count, for the workers' spin
  std::atomic<int> sleepers_{0};
  std::atomic<bool> stop_{false};
  std::atomic<bool> worker_ran_{false};      // in this batch
  std::vector<std::thread> workers_;
  long items_run_{0};
  long parallel_batches_{0};
};

}  // namespace shoal::runtime
