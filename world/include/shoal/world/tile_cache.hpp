#pragma once
// The tiles a vehicle holds: those under and around it, within a memory
// bound, loaded ahead of its motion, released behind it.
//
// Determinism contract. A query never looks at "whatever happens to be
// resident": for a point, each level has exactly one OWNER tile, a pure
// function of the index (tile i owns north [i*step + overlap/2,
// (i+1)*step + overlap/2), likewise east, so it holds the point with at least
// overlap/2 of margin). Queries use the finest level's owner and fall back to
// coarser levels only where that owner's value is no-data. The owner must be
// resident (TileNotResident otherwise): callers Ensure() the disc a substep
// will touch before integrating it. Prefetch only changes WHEN a tile is
// read from its source, never which tile answers — so a run is bit-identical
// whether tiles were cached, prefetched or loaded late.
//
// All discs here are in the TILE (index) frame; TiledSeabed maps scenario
// positions into it.
#include <cmath>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "shoal/world/tile_format.hpp"
#include "shoal/world/tile_source.hpp"

namespace shoal::world {

class TileNotResident : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

struct TileKey {
  int level_slot{0};  // position in TileCache::levels() (finest first)
  int i{0};
  int j{0};
  bool operator<(const TileKey& o) const {
    return level_slot != o.level_slot ? level_slot < o.level_slot : i != o.i ? i < o.i : j < o.j;
  }
  bool operator==(const TileKey& o) const { return level_slot == o.level_slot && i == o.i && j == o.j; }
};

// A tile of the index, as asked for from an asynchronous source.
struct TileRef {
  TileKey key;
  const TileLevel* level{nullptr};
  const TileInfo* info{nullptr};
};

struct TileCacheParams {
  std::size_t max_resident_bytes{256u << 20};  // bound on resident tile bytes (> 0)
  bool background_loading{true};              // Prefetch loads on a worker thread (else inline)
};

struct TileCacheStats {
  std::uint64_t sync_loads{0};        // loaded inside Ensure (a caller waited on the source)
  std::uint64_t background_loads{0};  // loaded ahead by Prefetch
  std::uint64_t queued{0};            // handed to the loader thread by Prefetch
  std::size_t inflight{0};            // queued or being read on the loader thread now
  std::uint64_t waits_on_inflight{0}; // Ensure waited for a background load already running
  std::uint64_t evictions{0};
  std::uint64_t offered{0};           // tiles installed through Offer (asynchronous source)
  std::size_t resident_tiles{0};
  std::size_t resident_bytes{0};
  std::size_t peak_resident_bytes{0};
};

class TileCache {
 public:
  // One level's tile grid, for queries.
  struct Level {
    const TileLevel* info{nullptr};
    double step_m{0.0};
    double inv_step{0.0};
    double half_overlap_m{0.0};
    double tile_size_m{0.0};
    int i_min{0}, j_min{0}, ni{0}, nj{0};
    struct Slot {
      const TileInfo* info{nullptr};  // null: no data there at this level
      const Tile* tile{nullptr};      // null: not resident
    };
    std::vector<Slot> slots;  // ni * nj, row-major in i
    // Owner tile slot of a point, or nullptr outside the level's grid.
    const Slot* Owner(double north_m, double east_m) const {
      const int i = static_cast<int>(std::floor((north_m - half_overlap_m) * inv_step)) - i_min;
      const int j = static_cast<int>(std::floor((east_m - half_overlap_m) * inv_step)) - j_min;
      if (i < 0 || j < 0 || i >= ni || j >= nj) return nullptr;
      return &slots[static_cast<std::size_t>(i) * nj + j];
    }
  };

  // Throws std::invalid_argument on an empty index or a zero memory bound.
  // A null source means tiles only arrive through Offer() (e.g. over LCM):
  // Ensure() then throws TileNotResident for a tile not yet offered, and
  // Prefetch() only records the path (what to keep and what Want() reports).
  TileCache(TileIndex index, std::shared_ptr<const TileSource> source, TileCacheParams params = {});
  ~TileCache();
  TileCache(const TileCache&) = delete;
  TileCache& operator=(const TileCache&) = delete;

  const TileIndex& index() const { return index_; }
  const std::vector<Level>& levels() const { return levels_; }  // finest first
  double finest_resolution_m() const { return levels_.front().info->resolution_m; }

  // Every tile a query inside the disc may need (owners, all levels) is resident.
  bool Covers(double north_m, double east_m, double radius_m) const;
  // Makes Covers() true, loading synchronously what is missing; then releases
  // tiles neither under the disc nor ahead (last Prefetch). Throws
  // std::runtime_error if the disc's tiles alone exceed the memory bound, or
  // the source's error (naming the tile) if one cannot be loaded.
  void Ensure(double north_m, double east_m, double radius_m);
  // Asks for the tiles along the path p + v t, t in [0, horizon_s], within
  // radius_m, nearest first, as far as the memory bound allows (never
  // evicting the last Ensure()d disc). Loads on the worker thread (or inline).
  void Prefetch(double north_m, double east_m, double v_north_mps, double v_east_mps, double horizon_s,
                double radius_m);
  TileCacheStats stats() const;

  // Asynchronous sources. Want(): declares the disc needed next and returns
  // its owner tiles that are not resident (finest level first); they are kept
  // when offered. Offer(): validates an arrived tile against its index entry
  // (TileFormatError naming it otherwise) and installs it; returns false (and
  // drops it) when no disc wants it any more (neither the last Ensure()d nor
  // Want()ed disc nor the Prefetch path). Keeps the memory bound by releasing
  // tiles nobody wants first.
  std::vector<TileRef> Want(double north_m, double east_m, double radius_m);
  bool Offer(std::unique_ptr<Tile> tile);
  // Tiles on the last Prefetch path that are not resident, nearest first, as
  // many as fit in the memory bound beside the resident ones (what an
  // asynchronous source should fetch ahead).
  std::vector<TileRef> MissingOnPath() const;
  // Index entry of a (level id, i, j); nullopt if the index has no such tile.
  std::optional<TileRef> Find(int level, int i, int j) const;

 private:
  void CheckAgainstIndex(const TileKey& k, const Tile& t) const;
  std::set<TileKey> KeepSet() const;
  std::vector<TileKey> OwnersInDisc(double north_m, double east_m, double radius_m) const;
  Level::Slot& SlotOf(const TileKey& k) { return levels_[k.level_slot].slots[SlotIndex(k)]; }
  std::size_t SlotIndex(const TileKey& k) const {
    const Level& l = levels_[k.level_slot];
    return static_cast<std::size_t>(k.i - l.i_min) * l.nj + static_cast<std::size_t>(k.j - l.j_min);
  }
  std::unique_ptr<Tile> LoadChecked(const TileKey& k) const;
  void Adopt();  // moves finished background loads in
  void Install(const TileKey& k, std::unique_ptr<Tile> tile);
  void Evict(const TileKey& k);
  void ReleaseExcept(const std::set<TileKey>& keep);
  void Worker();

  TileIndex index_;
  std::shared_ptr<const TileSource> source_;
  TileCacheParams params_;
  std::vector<Level> levels_;
  std::map<TileKey, std::unique_ptr<Tile>> resident_;
  std::set<TileKey> required_;           // last Ensure()d disc
  std::set<TileKey> pending_;            // last Want()ed disc
  std::vector<TileKey> wanted_;          // last Prefetch path, nearest first
  // Ensure's shortcut: bumped by every install, eviction, Want and Prefetch.
  std::uint64_t generation_{1};
  std::uint64_t ensured_generation_{0};  // generation_ when Ensure last finished
  std::vector<TileKey> ensured_keys_;    // the owners it made resident then
  TileCacheStats stats_;

  // Loader thread state (guarded by mu_).
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<TileKey> queue_;
  std::set<TileKey> queued_or_running_;
  std::vector<std::pair<TileKey, std::unique_ptr<Tile>>> done_;
  std::vector<std::unique_ptr<Tile>> trash_;  // evicted tiles the worker releases (munmap of a mapped 4 MB tile: ~0.2 ms)
  std::size_t inflight_bytes_{0};
  bool stop_{false};
  std::thread worker_;
};

}  // namespace shoal::world
