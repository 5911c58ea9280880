#include "shoal/runtime/work_pool.hpp"

#include <chrono>

namespace shoal::runtime {
namespace {

// A worker with nothing to do spins this long before it sleeps: the next
// batch comes one window later, after the window's serial part (tens of
// microseconds), and a futex wake-up costs about as much as that.
constexpr auto kSpin = std::chrono::microseconds(200);

void Relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#else
  std::this_thread::yield();
#endif
}

}  // namespace

WorkPool::WorkPool(int threads) {
  for (int i = 1; i < threads; ++i) workers_.emplace_back([this] { Worker(); });
}

WorkPool::~WorkPool() {
  stop_ = true;
  {
    std::lock_guard<std::mutex> lock(mu_);
    wake_.notify_all();
  }
  for (auto& t : workers_) t.join();
}

void WorkPool::Submit(std::function<void()> work, std::function<void()> finish) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    items_.emplace_back(std::move(work), std::move(finish));
  }
  if (workers_.empty()) return;
  submitted_.fetch_add(1);
  if (sleepers_.load() > 0) {
    std::lock_guard<std::mutex> lock(mu_);
    wake_.notify_one();
  }
}

WorkPool::Item* WorkPool::Take(bool from_back) {
  std::lock_guard<std::mutex> lock(mu_);
  while (next_ < items_.size() && items_[next_].taken) ++next_;
  if (next_ >= items_.size()) return nullptr;
  if (!from_back) {
    items_[next_].taken = true;
    return &items_[next_++];
  }
  for (std::size_t i = items_.size(); i-- > next_;) {
    if (!items_[i].taken) {
      items_[i].taken = true;
      return &items_[i];
    }
  }
  return nullptr;
}

void WorkPool::RunWork(Item& it) {
  try {
    it.work();
  } catch (...) {
    it.error = std::current_exception();  // rethrown by Step, on the loop's thread
  }
  it.done.store(true, std::memory_order_release);  // the item is the loop's from here on
}

bool WorkPool::FinishNext() {
  Item& it = items_[finished_];
  if (!it.done.load(std::memory_order_acquire)) return false;
  ++finished_;
  ++items_run_;
  const std::exception_ptr error = it.error;
  std::function<void()> finish = std::move(it.finish);  // `it` may go with the batch below
  if (finished_ == items_.size()) {
    // The batch is over: every item's work is done, so no worker holds one.
    std::lock_guard<std::mutex> lock(mu_);
    EndBatch();
  }
  if (error) {
    // The finishes before it have run; the rest of the batch is dropped
    // (the run ends), once no worker holds any of it.
    std::vector<std::size_t> taken;
    {
      std::lock_guard<std::mutex> lock(mu_);
      for (std::size_t i = finished_; i < items_.size(); ++i) {
        if (items_[i].taken) taken.push_back(i);
        items_[i].taken = true;
      }
      next_ = items_.size();
    }
    for (const std::size_t i : taken) {
      while (!items_[i].done.load(std::memory_order_acquire)) Relax();
    }
    {
      std::lock_guard<std::mutex> lock(mu_);
      EndBatch();
    }
    std::rethrow_exception(error);
  }
  if (finish) finish();  // may Submit: into this batch or the next
  return true;
}

void WorkPool::EndBatch() {
  items_.clear();
  next_ = 0;
  finished_ = 0;
  if (worker_ran_.exchange(false)) ++parallel_batches_;
}

bool WorkPool::HelpOne() {
  Item* it = Take(true);
  if (!it) return false;
  RunWork(*it);
  return true;
}

void WorkPool::WaitNext() {
  const Item& it = items_[finished_];
  while (!it.done.load(std::memory_order_acquire)) Relax();
}

bool WorkPool::Step() {
  if (!pending()) return false;
  if (!FinishNext() && !HelpOne()) WaitNext();  // the next item is taken: its work is under way
  return true;
}

void WorkPool::Run() {
  for (std::size_t left = items_.size() - finished_; left > 0;) {
    if (FinishNext()) {
      --left;
    } else if (!HelpOne()) {
      WaitNext();
    }
  }
}

void WorkPool::Worker() {
  std::uint64_t seen = submitted_.load();
  while (!stop_) {
    if (Item* it = Take(false)) {
      worker_ran_.store(true, std::memory_order_relaxed);
      RunWork(*it);
      continue;
    }
    // Nothing to take: spin until the next Submit, then sleep.
    const auto until = std::chrono::steady_clock::now() + kSpin;
    std::uint64_t now_seen = seen;
    for (int i = 0; (now_seen = submitted_.load()) == seen && !stop_; ++i) {
      if ((i & 63) == 63 && std::chrono::steady_clock::now() > until) break;
      Relax();
    }
    if (now_seen == seen && !stop_) {
      std::unique_lock<std::mutex> lock(mu_);
      sleepers_.fetch_add(1);
      wake_.wait(lock, [&] { return stop_.load() || submitted_.load() != seen || next_ < items_.size(); });
      sleepers_.fetch_sub(1);
    }
    seen = submitted_.load();
  }
}

}  // namespace shoal::runtime
