// Bathymetry figures: tile load, DepthAt and RayRange cost, Ensure cost and
// resident memory along a 20 km transit. Tiles are written directly in the
// tile format (a sloped plane), so the run-time path is measured alone; the
// tiler's own throughput is BM_TilerNode.
#include <benchmark/benchmark.h>

#include "tile_row.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>

#include "shoal/world/projection.hpp"
#include "shoal/world/random.hpp"
#include "shoal/world/tiled_seabed.hpp"
#include "shoal/world/tiler.hpp"

namespace shoal::world {
namespace {

const Geodetic kOrigin{36.80, -121.90, 0.0};

// A row of `count` tiles along east, a sloped plane.
std::string WriteTileRow(const std::string& name, double size_m, double res_m, double overlap_m, int count) {
  return bench::WriteTileRow("world_" + name, kOrigin, size_m, res_m, overlap_m, count,
                             [res_m](int r, std::int64_t east_node) {
                               return 80.0 + 0.01 * r * res_m + 0.002 * static_cast<double>(east_node) * res_m;
                             });
}

void BM_TileLoad_1000m_1m(benchmark::State& state) {
  const std::string dir = WriteTileRow("load", 1000, 1, 250, 1);
  // Arg 0: Tile::Map (page cache, MAP_POPULATE). Arg 1: Tile::Read, what the
  // vehicle's cache uses: O_DIRECT from the disk into a recycled buffer (on
  // the loader thread, so it is wall time the physics does not wait for).
  const bool direct = state.range(0) != 0;
  for (auto _ : state) {
    auto t = direct ? Tile::Read(dir + "/t0.shtile") : Tile::Map(dir + "/t0.shtile");
    benchmark::DoNotOptimize(t->Node(500, 500));
  }
  state.counters["tile_MB"] = 1001.0 * 1001 * 4 / 1e6;
}
BENCHMARK(BM_TileLoad_1000m_1m)->ArgName("read")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

struct Resident {
  Resident() {
    auto src = std::make_shared<FileTileSource>(WriteTileRow("query", 1000, 1, 250, 2));
    seabed = std::make_unique<TiledSeabed>(src->ReadIndex(), src, kOrigin);
    seabed->Ensure(500, 800, 700);
  }
  std::unique_ptr<TiledSeabed> seabed;
};
Resident& Shared() {
  static Resident r;
  return r;
}

void BM_DepthAt(benchmark::State& state) {
  TiledSeabed& s = *Shared().seabed;
  const CounterRng rng(1, "bench", "depth");
  std::vector<Eigen::Vector2d> pts(4096);
  for (std::size_t k = 0; k < pts.size(); ++k)
    pts[k] = {200 + 600 * rng.Uniform(0, 2 * k), 200 + 1200 * rng.Uniform(0, 2 * k + 1)};  // spans the seam
  std::size_t k = 0;
  for (auto _ : state) {
    const Eigen::Vector2d& p = pts[k++ & 4095];
    benchmark::DoNotOptimize(s.DepthAt(p.x(), p.y()));
  }
}
BENCHMARK(BM_DepthAt);

// What the vehicle node pays before every substep: Ensure() of a 50 m disc
// creeping 4 cm per substep (2 m/s, 20 ms) over resident tiles.
void BM_EnsureEverySubstep(benchmark::State& state) {
  TiledSeabed& s = *Shared().seabed;
  double east = 600.0;
  for (auto _ : state) {
    east = east > 1000.0 ? 600.0 : east + 0.04;
    s.Ensure(500.0, east, 50.0);
  }
}
BENCHMARK(BM_EnsureEverySubstep);

void BM_RayRange_DvlBeam(benchmark::State& state) {
  TiledSeabed& s = *Shared().seabed;
  const double k = std::sin(M_PI / 6) / std::sqrt(2.0), z = std::cos(M_PI / 6);
  const Eigen::Vector3d beams[4] = {{k, k, z}, {-k, k, z}, {-k, -k, z}, {k, -k, z}};
  const CounterRng rng(1, "bench", "ray");
  std::size_t i = 0;
  for (auto _ : state) {
    const Eigen::Vector3d o(300 + 400 * rng.Uniform(0, i), 300 + 1000 * rng.Uniform(1, i), 20.0);  // ~60 m altitude
    benchmark::DoNotOptimize(s.RayRange(o, beams[i & 3], 80.0));
    ++i;
  }
}
BENCHMARK(BM_RayRange_DvlBeam);

// 20 km at 2 m/s, Ensure every 0.2 s window (radius 100 m), Prefetch every 10 s
// (300 s ahead), 1000 m tiles with 250 m overlap at 2 m nodes (1 MB each).
void BM_Transit20km(benchmark::State& state) {
  const bool background = state.range(0) != 0;
  auto src = std::make_shared<FileTileSource>(WriteTileRow("transit", 1000, 2, 250, 28));
  const TileIndex index = src->ReadIndex();
  for (auto _ : state) {
    TileCacheParams p;
    p.max_resident_bytes = 8 * index.levels[0].tiles[0].bytes;
    p.background_loading = background;
    TiledSeabed s(index, src, kOrigin, p);
    double worst_ensure_us = 0.0, sum = 0.0;
    std::size_t peak_bytes = 0;
    int calls = 0, slow = 0;
    for (int step = 0; step <= 100000; ++step) {
      const double t = 0.2 * step, e = 2.0 * t;
      if (step % 50 == 0) s.Prefetch(500, e, 0, 2.0, 300.0, 100.0);
      const auto t0 = std::chrono::steady_clock::now();
      s.Ensure(500, e, 100.0);
      const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
      worst_ensure_us = std::max(worst_ensure_us, us);
      slow += us > 100.0 ? 1 : 0;
      sum += s.DepthAt(500, e);
      peak_bytes = std::max(peak_bytes, s.cache().stats().resident_bytes);
      ++calls;
    }
    benchmark::DoNotOptimize(sum);
    const TileCacheStats st = s.cache().stats();
    state.counters["worst_ensure_us"] = worst_ensure_us;
    state.counters["peak_resident_MB"] = static_cast<double>(st.peak_resident_bytes) / 1e6;
    state.counters["bound_MB"] = static_cast<double>(p.max_resident_bytes) / 1e6;
    state.counters["sync_loads"] = static_cast<double>(st.sync_loads);
    state.counters["bg_loads"] = static_cast<double>(st.background_loads);
    state.counters["ensures"] = calls;
    state.counters["ensures_over_100us"] = slow;
  }
}
BENCHMARK(BM_Transit20km)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(1);

// Offline tiler cost per output node (exact LocalFrame + PROJ + bilinear,
// with the z fixed-point iteration).
void BM_TilerNode(benchmark::State& state) {
  const Projection utm(32610);
  double x = 0, y = 0;
  utm.FromLatLon(kOrigin.lat_deg, kOrigin.lon_deg, &x, &y);
  Dem d;
  d.source = "bench";
  d.epsg = 32610;
  d.cols = d.rows = 60;
  d.dx = 10;
  d.dy = -10;
  d.x0 = x - 300;
  d.y0 = y + 300;
  d.values.assign(3600, -80.0f);
  const auto dir = std::filesystem::temp_directory_path() / "shoal_bench_world_tiler";
  std::filesystem::remove_all(dir);
  TilerOptions o;
  o.tile_size_m = 200;
  o.resolution_m = 2;
  o.overlap_m = 50;
  o.out_dir = dir.string();
  o.origin = kOrigin;
  std::size_t nodes = 0;
  for (auto _ : state) {
    std::filesystem::remove_all(dir);
    const TilerReport r = BuildTiles(d, o);
    nodes += r.level.tiles.size() * 101 * 101;
  }
  state.counters["ns_per_node"] = benchmark::Counter(static_cast<double>(nodes), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_TilerNode)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace shoal::world

BENCHMARK_MAIN();
