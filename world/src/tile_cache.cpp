#include "shoal/world/tile_cache.hpp"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <cmath>

namespace shoal::world {

TileCache::TileCache(TileIndex index, std::shared_ptr<const TileSource> source, TileCacheParams params)
    : index_(std::move(index)), source_(std::move(source)), params_(params) {
  if (index_.levels.empty()) throw std::invalid_argument("tile cache: the tile index has no levels");
  if (params_.max_resident_bytes == 0) throw std::invalid_argument("tile cache: max_resident_bytes must be > 0");
  std::vector<const TileLevel*> order;
  for (const TileLevel& l : index_.levels) order.push_back(&l);
  // Finest first; equal resolutions by level id, so the order is a function of the index.
  std::sort(order.begin(), order.end(), [](const TileLevel* a, const TileLevel* b) {
    return a->resolution_m != b->resolution_m ? a->resolution_m < b->resolution_m : a->level < b->level;
  });
  for (const TileLevel* l : order) {
    Level g;
    g.info = l;
    g.step_m = l->step_m();
    g.inv_step = 1.0 / g.step_m;
    g.half_overlap_m = 0.5 * (l->nodes_per_side - 1 - l->step_nodes) * l->resolution_m;
    g.tile_size_m = (l->nodes_per_side - 1) * l->resolution_m;
    g.i_min = l->i_min;
    g.j_min = l->j_min;
    g.ni = l->i_max - l->i_min + 1;
    g.nj = l->j_max - l->j_min + 1;
    g.slots.resize(static_cast<std::size_t>(g.ni) * g.nj);
    for (const TileInfo& t : l->tiles) g.slots[static_cast<std::size_t>(t.i - g.i_min) * g.nj + (t.j - g.j_min)].info = &t;
    levels_.push_back(std::move(g));
  }
  if (params_.background_loading && source_) worker_ = std::thread([this] { Worker(); });
}

TileCache::~TileCache() {
  {
    std::lock_guard<std::mutex> lk(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  if (worker_.joinable()) worker_.join();
}

std::vector<TileKey> TileCache::OwnersInDisc(double north_m, double east_m, double radius_m) const {
  constexpr double kSlack_m = 1e-6;  // rounding margin: never miss an owner that touches the disc
  const double r = std::max(radius_m, 0.0) + kSlack_m;
  std::vector<TileKey> keys;
  for (int s = 0; s < static_cast<int>(levels_.size()); ++s) {
    const Level& l = levels_[s];
    const int i0 = std::max(static_cast<int>(std::floor((north_m - r - l.half_overlap_m) * l.inv_step)), l.i_min);
    const int i1 = std::min(static_cast<int>(std::floor((north_m + r - l.half_overlap_m) * l.inv_step)), l.i_min + l.ni - 1);
    const int j0 = std::max(static_cast<int>(std::floor((east_m - r - l.half_overlap_m) * l.inv_step)), l.j_min);
    const int j1 = std::min(static_cast<int>(std::floor((east_m + r - l.half_overlap_m) * l.inv_step)), l.j_min + l.nj - 1);
    for (int i = i0; i <= i1; ++i) {
      for (int j = j0; j <= j1; ++j) {
        const TileKey k{s, i, j};
        if (!l.slots[SlotIndex(k)].info) continue;
        // Distance from the disc centre to the tile's owner rectangle.
        const double n_lo = i * l.step_m + l.half_overlap_m, e_lo = j * l.step_m + l.half_overlap_m;
        const double dn = std::max({n_lo - north_m, 0.0, north_m - (n_lo + l.step_m)});
        const double de = std::max({e_lo - east_m, 0.0, east_m - (e_lo + l.step_m)});
        if (dn * dn + de * de <= r * r) keys.push_back(k);
      }
    }
  }
  return keys;
}

void TileCache::CheckAgainstIndex(const TileKey& k, const Tile& t) const {
  const Level& l = levels_[k.level_slot];
  const TileHeader& h = t.header();
  const int n = l.info->nodes_per_side;
  const std::int64_t s = l.info->step_nodes;
  if (h.level != l.info->level || h.tile_i != k.i || h.tile_j != k.j || static_cast<int>(h.rows) != n ||
      static_cast<int>(h.cols) != n || h.first_node_north != k.i * s || h.first_node_east != k.j * s ||
      h.resolution_m != l.info->resolution_m) {
    throw TileFormatError(t.name() + ": tile header does not match its index entry (level " +
                          std::to_string(l.info->level) + ", tile " + std::to_string(k.i) + ", " +
                          std::to_string(k.j) + ")");
  }
}

std::unique_ptr<Tile> TileCache::LoadChecked(const TileKey& k) const {
  const Level& l = levels_[k.level_slot];
  const TileInfo& info = *l.slots[SlotIndex(k)].info;
  if (!source_) {
    throw TileNotResident("bathymetry tile " + info.file + " (level " + std::to_string(l.info->level) +
                          ") has not arrived: with an asynchronous source, Want() it and Offer() it first");
  }
  std::unique_ptr<Tile> t = source_->Load(*l.info, info);
  CheckAgainstIndex(k, *t);
  return t;
}

std::set<TileKey> TileCache::KeepSet() const {
  std::set<TileKey> keep = required_;
  keep.insert(pending_.begin(), pending_.end());
  keep.insert(wanted_.begin(), wanted_.end());
  return keep;
}

std::optional<TileRef> TileCache::Find(int level, int i, int j) const {
  for (int s = 0; s < static_cast<int>(levels_.size()); ++s) {
    const Level& l = levels_[s];
    if (l.info->level != level) continue;
    if (i < l.i_min || j < l.j_min || i >= l.i_min + l.ni || j >= l.j_min + l.nj) return std::nullopt;
    const TileKey k{s, i, j};
    const TileInfo* info = l.slots[SlotIndex(k)].info;
    if (!info) return std::nullopt;
    return TileRef{k, l.info, info};
  }
  return std::nullopt;
}

std::vector<TileRef> TileCache::Want(double north_m, double east_m, double radius_m) {
  Adopt();
  const std::vector<TileKey> keys = OwnersInDisc(north_m, east_m, radius_m);
  pending_ = std::set<TileKey>(keys.begin(), keys.end());
  ++generation_;
  std::vector<TileRef> missing;
  for (const TileKey& k : keys) {
    const Level& l = levels_[k.level_slot];
    const Level::Slot& slot = l.slots[SlotIndex(k)];
    if (!slot.tile) missing.push_back({k, l.info, slot.info});
  }
  return missing;
}

std::vector<TileRef> TileCache::MissingOnPath() const {
  std::vector<TileRef> missing;
  std::size_t bytes = stats_.resident_bytes;
  for (const TileKey& k : wanted_) {
    const Level& l = levels_[k.level_slot];
    const Level::Slot& slot = l.slots[SlotIndex(k)];
    if (slot.tile) continue;
    if (bytes + slot.info->bytes > params_.max_resident_bytes) break;
    bytes += slot.info->bytes;
    missing.push_back({k, l.info, slot.info});
  }
  return missing;
}

bool TileCache::Offer(std::unique_ptr<Tile> tile) {
  const TileHeader& h = tile->header();
  const std::optional<TileRef> ref = Find(h.level, h.tile_i, h.tile_j);
  if (!ref) {
    throw TileFormatError(tile->name() + ": level " + std::to_string(h.level) + " tile " +
                          std::to_string(h.tile_i) + ", " + std::to_string(h.tile_j) + " is not in the tile index");
  }
  CheckAgainstIndex(ref->key, *tile);
  const std::set<TileKey> keep = KeepSet();
  if (!keep.count(ref->key)) return false;
  if (resident_.count(ref->key)) return true;  // a duplicate: the same bytes are already in
  if (stats_.resident_bytes + tile->bytes() > params_.max_resident_bytes) ReleaseExcept(keep);
  Install(ref->key, std::move(tile));
  ++stats_.offered;
  return true;
}

void TileCache::Install(const TileKey& k, std::unique_ptr<Tile> tile) {
  ++generation_;
  SlotOf(k).tile = tile.get();
  stats_.resident_bytes += tile->bytes();
  stats_.peak_resident_bytes = std::max(stats_.peak_resident_bytes, stats_.resident_bytes);
  resident_[k] = std::move(tile);
}

void TileCache::Evict(const TileKey& k) {
  ++generation_;
  auto it = resident_.find(k);
  if (it == resident_.end()) return;
  SlotOf(k).tile = nullptr;
  stats_.resident_bytes -= it->second->bytes();
  ++stats_.evictions;
  if (worker_.joinable()) {  // unmapping is slow: off the caller's (physics) thread
    {
      std::lock_guard<std::mutex> lk(mu_);
      trash_.push_back(std::move(it->second));
    }
    cv_.notify_all();
  }
  resident_.erase(it);
}

void TileCache::ReleaseExcept(const std::set<TileKey>& keep) {
  std::vector<TileKey> drop;
  for (const auto& [k, t] : resident_) {
    if (!keep.count(k)) drop.push_back(k);
  }
  for (const TileKey& k : drop) Evict(k);
}

void TileCache::Adopt() {
  std::vector<std::pair<TileKey, std::unique_ptr<Tile>>> done;
  {
    std::lock_guard<std::mutex> lk(mu_);
    done.swap(done_);
    for (const auto& d : done) inflight_bytes_ -= levels_[d.first.level_slot].slots[SlotIndex(d.first)].info->bytes;
  }
  for (auto& [k, t] : done) {
    if (t && !resident_.count(k)) {
      Install(k, std::move(t));
      ++stats_.background_loads;
    }
  }
}

bool TileCache::Covers(double north_m, double east_m, double radius_m) const {
  for (const TileKey& k : OwnersInDisc(north_m, east_m, radius_m)) {
    if (!levels_[k.level_slot].slots[SlotIndex(k)].tile) return false;
  }
  return true;
}

void TileCache::Ensure(double north_m, double east_m, double radius_m) {
  Adopt();
  const std::vector<TileKey> keys = OwnersInDisc(north_m, east_m, radius_m);
  // Called before every physics substep: when the disc needs the same owners
  // as last time and nothing was installed, released or re-planned since,
  // everything below would find nothing to do.
  if (generation_ == ensured_generation_ && keys == ensured_keys_) return;
  std::size_t need = 0;
  for (const TileKey& k : keys) need += levels_[k.level_slot].slots[SlotIndex(k)].info->bytes;
  if (need > params_.max_resident_bytes) {
    throw std::runtime_error("tile cache: the " + std::to_string(keys.size()) + " tiles under a disc of radius " +
                             std::to_string(radius_m) + " m need " + std::to_string(need) +
                             " bytes, above max_resident_bytes = " + std::to_string(params_.max_resident_bytes));
  }
  required_ = std::set<TileKey>(keys.begin(), keys.end());
  for (const TileKey& k : keys) {
    if (resident_.count(k)) continue;
    bool waited = false;
    {
      std::unique_lock<std::mutex> lk(mu_);
      auto q = std::find(queue_.begin(), queue_.end(), k);
      if (q != queue_.end()) {  // not started: take it over
        queue_.erase(q);
        queued_or_running_.erase(k);
        inflight_bytes_ -= levels_[k.level_slot].slots[SlotIndex(k)].info->bytes;
      } else if (queued_or_running_.count(k)) {  // being read now: wait for it
        cv_.wait(lk, [&] { return !queued_or_running_.count(k); });
        waited = true;
      }
    }
    if (waited) {
      ++stats_.waits_on_inflight;
      Adopt();
    }
    if (!resident_.count(k)) {
      // Release behind first, so the bound holds while loading.
      ReleaseExcept(KeepSet());
      Install(k, LoadChecked(k));
      ++stats_.sync_loads;
    }
  }
  ReleaseExcept(KeepSet());
  // Over the bound: drop prefetched tiles farthest ahead first.
  for (auto it = wanted_.rbegin(); it != wanted_.rend() && stats_.resident_bytes > params_.max_resident_bytes; ++it) {
    if (!required_.count(*it) && !pending_.count(*it)) Evict(*it);
  }
  ensured_keys_ = keys;
  ensured_generation_ = generation_;
}

void TileCache::Prefetch(double north_m, double east_m, double v_north_mps, double v_east_mps, double horizon_s,
                         double radius_m) {
  Adopt();
  const double speed = std::hypot(v_north_mps, v_east_mps);
  const double length = speed * std::max(horizon_s, 0.0);
  const double spacing = std::max(radius_m, 0.5 * levels_.front().step_m);
  const int samples = static_cast<int>(std::ceil(length / spacing));
  std::vector<TileKey> wanted;
  std::set<TileKey> seen;
  for (int s = 0; s <= samples; ++s) {
    const double t = samples == 0 ? 0.0 : std::min(1.0, static_cast<double>(s) / samples) * std::max(horizon_s, 0.0);
    for (const TileKey& k : OwnersInDisc(north_m + v_north_mps * t, east_m + v_east_mps * t, radius_m)) {
      if (seen.insert(k).second) wanted.push_back(k);
    }
  }
  wanted_ = wanted;
  ++generation_;
  ReleaseExcept(KeepSet());
  if (!source_) return;  // an asynchronous source: the caller asks for what Want() reports

  std::vector<TileKey> inline_loads;
  {
    std::lock_guard<std::mutex> lk(mu_);
    // Drop queued requests that are no longer on the path.
    for (auto it = queue_.begin(); it != queue_.end();) {
      if (!seen.count(*it)) {
        inflight_bytes_ -= levels_[it->level_slot].slots[SlotIndex(*it)].info->bytes;
        queued_or_running_.erase(*it);
        it = queue_.erase(it);
      } else {
        ++it;
      }
    }
    std::size_t bytes = stats_.resident_bytes + inflight_bytes_;
    for (const TileKey& k : wanted_) {
      if (resident_.count(k) || queued_or_running_.count(k)) continue;
      const std::size_t b = levels_[k.level_slot].slots[SlotIndex(k)].info->bytes;
      if (bytes + b > params_.max_resident_bytes) break;
      bytes += b;
      if (params_.background_loading) {
        queue_.push_back(k);
        queued_or_running_.insert(k);
        ++stats_.queued;
        inflight_bytes_ += b;
      } else {
        inline_loads.push_back(k);
      }
    }
  }
  cv_.notify_all();
  for (const TileKey& k : inline_loads) {
    try {
      Install(k, LoadChecked(k));
      ++stats_.background_loads;
    } catch (const std::exception&) {
      // A bad tile is reported by the Ensure() that needs it, not here.
    }
  }
}

void TileCache::Worker() {
  // The loader only waits on the disk and moves pointers: run it at idle
  // priority so its wake-ups never preempt a physics thread on a busy core.
  sched_param idle{};
  (void)pthread_setschedparam(pthread_self(), SCHED_IDLE, &idle);
  for (;;) {
    TileKey k;
    std::vector<std::unique_ptr<Tile>> trash;
    {
      std::unique_lock<std::mutex> lk(mu_);
      cv_.wait(lk, [&] { return stop_ || !queue_.empty() || !trash_.empty(); });
      if (stop_) return;
      trash.swap(trash_);
      if (queue_.empty()) {
        lk.unlock();
        trash.clear();
        continue;
      }
      k = queue_.front();
      queue_.pop_front();
    }
    trash.clear();
    std::unique_ptr<Tile> t;
    try {
      t = LoadChecked(k);
    } catch (const std::exception&) {
      // Left for Ensure() to load (and report) synchronously.
    }
    {
      std::lock_guard<std::mutex> lk(mu_);
      done_.emplace_back(k, std::move(t));
      queued_or_running_.erase(k);
    }
    cv_.notify_all();
  }
}

TileCacheStats TileCache::stats() const {
  TileCacheStats s = stats_;
  s.resident_tiles = resident_.size();
  {
    std::lock_guard<std::mutex> lk(mu_);
    s.inflight = queued_or_running_.size() + done_.size();  // done_: read, not adopted yet
  }
  return s;
}

}  // namespace shoal::world
