#pragma once
// The last `depth` values of a stream keyed by an increasing stamp (a sim
// time): what the caches that answer re-requests keep (a publisher's
// StreamCache, a controller's commands by window). A ring of reused slots,
// so keeping a value is a copy into storage that already has its capacity,
// not a tree node allocated and freed per window.
//
// Stamps come in increasing order in a run; an older stamp is still kept in
// order (and, when the ring is full and it is older than everything kept,
// dropped, as the oldest would be).
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace shoal::world {

template <class T>
class Recent {
 public:
  explicit Recent(std::size_t depth) : slots_(depth > 0 ? depth : 1) {}

  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  std::int64_t newest_stamp() const { return At(size_ - 1).first; }  // not empty()

  // Keeps `v` at `stamp`, replacing a value kept there.
  void Put(std::int64_t stamp, const T& v) {
    const bool newest = size_ == 0 || stamp > At(size_ - 1).first;  // the usual case: no search
    if (auto* e = newest ? nullptr : FindEntry(stamp)) {
      e->second = v;
      return;
    }
    if (size_ == slots_.size()) {
      if (stamp < At(0).first) return;  // older than everything kept: the oldest goes anyway
      head_ = (head_ + 1) % slots_.size();  // drop the oldest: its slot becomes the newest
      --size_;
    }
    ++size_;
    auto& slot = At(size_ - 1);
    slot.first = stamp;
    slot.second = v;
    // Out of order (rare): move it back to its place.
    if (!newest) {
      for (std::size_t i = size_ - 1; i > 0 && At(i - 1).first > stamp; --i) std::swap(At(i - 1), At(i));
    }
  }

  const T* Find(std::int64_t stamp) const {
    const auto* e = const_cast<Recent*>(this)->FindEntry(stamp);
    return e ? &e->second : nullptr;
  }

 private:
  using Entry = std::pair<std::int64_t, T>;
  Entry& At(std::size_t i) { return slots_[(head_ + i) % slots_.size()]; }
  const Entry& At(std::size_t i) const { return slots_[(head_ + i) % slots_.size()]; }
  // Binary search over the kept stamps (in increasing order).
  Entry* FindEntry(std::int64_t stamp) {
    std::size_t lo = 0, hi = size_;
    while (lo < hi) {
      const std::size_t mid = (lo + hi) / 2;
      if (At(mid).first < stamp) {
        lo = mid + 1;
      } else {
        hi = mid;
      }
    }
    return lo < size_ && At(lo).first == stamp ? &At(lo) : nullptr;
  }

  std::vector<Entry> slots_;
  std::size_t head_{0};  // the oldest kept
  std::size_t size_{0};
};

}  // namespace shoal::world
