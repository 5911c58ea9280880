// Ocean-data query cost on a synthetic ~1 GB non-uniform grid
// (4 times x 50 log-spaced depths x 360 Mercator-spaced lats x 360 jittered
// lons x 5 variables), against naive baselines measured in the same run:
//   Naive_StdMap - std::map lower/upper_bound per axis (what a first version does)
//   Paper_BinarySearch - std::upper_bound per axis over the axis vector (the paper)
// and the load time of the 1 GB binary (built in /tmp, deleted at exit).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <vector>

#include "shoal/environment/binary_format.hpp"
#include "shoal/environment/interpolation.hpp"
#include "shoal/world/random.hpp"

namespace env = shoal::environment;

namespace {

constexpr std::size_t kNt = 4, kNd = 50, kNla = 360, kNlo = 360;
constexpr int kNv = 5;
constexpr std::size_t kQueries = 1 << 20;

struct Fixture {
  std::string path;
  env::Grid grid;  // file mapping, pages populated
  env::Grid huge;  // copied into transparent huge pages
  std::vector<env::Position> random_p, path_p;
  std::vector<double> random_t, path_t;
  std::map<double, std::size_t> maps[4];
  double write_s{0.0};
};

Fixture* g_fixture = nullptr;

double Seconds(std::chrono::steady_clock::time_point a) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
}

env::Grid BuildGrid() {
  std::vector<double> t(kNt), d(kNd), la(kNla), lo(kNlo);
  for (std::size_t i = 0; i < kNt; ++i) t[i] = 3600.0 * static_cast<double>(i * i + i);
  for (std::size_t i = 0; i < kNd; ++i) d[i] = 2.0 * std::expm1(0.09 * static_cast<double>(i));  // 0 .. ~160 m
  for (std::size_t i = 0; i < kNla; ++i) {  // Mercator: equal steps in y
    const double y = 0.6 + 0.0004 * static_cast<double>(i);
    la[i] = (2.0 * std::atan(std::exp(y)) - M_PI / 2.0) * 180.0 / M_PI;
  }
  for (std::size_t i = 0; i < kNlo; ++i) {
    lo[i] = -122.5 + 0.0025 * static_cast<double>(i) + 0.0008 * std::sin(0.37 * static_cast<double>(i));
  }
  std::vector<double> data(kNt * kNd * kNla * kNlo * kNv);
  for (std::size_t i = 0; i < data.size(); ++i) {
    data[i] = 10.0 + static_cast<double>(shoal::world::Mix64(i) >> 40) * 1e-6;
  }
  std::vector<env::VariableInfo> vars;
  for (int v = 0; v < kNv; ++v) vars.push_back({"var" + std::to_string(v), "", ""});
  return env::Grid(env::Axis("time_s", t), env::Axis("depth_m", d), env::Axis("lat_deg", la),
                   env::Axis("lon_deg", lo), vars, std::move(data));
}

Fixture& Get() {
  if (g_fixture != nullptr) return *g_fixture;
  g_fixture = new Fixture;
  Fixture& f = *g_fixture;
  f.path = "/tmp/shoal_bench_environment_" + std::to_string(::getpid()) + ".bin";
  {
    const env::Grid mem = BuildGrid();
    const auto t0 = std::chrono::steady_clock::now();
    env::WriteBinary(mem, f.path);
    f.write_s = Seconds(t0);
  }
  f.grid = env::MapBinary(f.path, {true, false});
  f.huge = env::MapBinary(f.path, {false, true});
  const env::Grid& g = f.grid;
  const shoal::world::CounterRng rng(1, "bench", "queries");
  auto in = [](const env::Axis& a, double u) { return a.front() + (a.back() - a.front()) * u; };
  for (std::size_t k = 0; k < kQueries; ++k) {
    const auto ki = static_cast<std::int64_t>(k);
    f.random_p.push_back({in(g.lat_deg(), rng.Uniform(ki, 1)), in(g.lon_deg(), rng.Uniform(ki, 2)),
                          in(g.depth_m(), rng.Uniform(ki, 3))});
    f.random_t.push_back(in(g.time_s(), rng.Uniform(ki, 0)));
  }
  // A vehicle at 1.5 m/s, 20 ms substeps, slowly turning, yo-yo in depth 2..80 m.
  double lat = in(g.lat_deg(), 0.4), lon = in(g.lon_deg(), 0.4), heading = 0.3, time = 100.0;
  for (std::size_t k = 0; k < kQueries; ++k) {
    const double step_m = 1.5 * 0.02;
    heading += 0.0005;
    lat += step_m * std::cos(heading) / 111000.0;
    lon += step_m * std::sin(heading) / (111000.0 * std::cos(lat * M_PI / 180.0));
    const double depth = 41.0 + 39.0 * std::sin(static_cast<double>(k) * 2e-4);
    time += 0.02;
    f.path_p.push_back({lat, lon, depth});
    f.path_t.push_back(time);
  }
  for (int a = 0; a < 4; ++a) {
    const auto& v = g.axis(static_cast<env::Grid::AxisId>(a)).values();
    for (std::size_t i = 0; i < v.size(); ++i) f.maps[a][v[i]] = i;
  }
  return f;
}

// Baseline interpolation after the per-axis search (16 corners, all variables).
template <typename Find>
void NaiveQuery(const env::Grid& g, double t, const env::Position& p, Find find, double* out) {
  const double x[4] = {t, p.depth_m, p.lat_deg, p.lon_deg};
  std::size_t i0[4];
  double w[4];
  for (int a = 0; a < 4; ++a) {
    const auto& v = g.axis(static_cast<env::Grid::AxisId>(a)).values();
    i0[a] = find(a, x[a]);
    w[a] = (x[a] - v[i0[a]]) / (v[i0[a] + 1] - v[i0[a]]);
  }
  for (int var = 0; var < kNv; ++var) out[var] = 0.0;
  for (int c = 0; c < 16; ++c) {
    double wc = 1.0;
    std::size_t idx[4];
    for (int a = 0; a < 4; ++a) {
      const bool hi = (c >> a) & 1;
      wc *= hi ? w[a] : 1.0 - w[a];
      idx[a] = i0[a] + (hi ? 1 : 0);
    }
    const double* corner = g.data() + g.Offset(idx[0], idx[1], idx[2], idx[3]);
    for (int var = 0; var < kNv; ++var) out[var] += wc * corner[var];
  }
}

std::size_t MapFind(const Fixture& f, int a, double x) {
  auto it = f.maps[a].upper_bound(x);
  const std::size_t n = f.maps[a].size();
  const std::size_t i = it == f.maps[a].end() ? n - 1 : it->second;
  return std::min(i == 0 ? 0 : i - 1, n - 2);
}

std::size_t BinaryFind(const env::Grid& g, int a, double x) {
  const auto& v = g.axis(static_cast<env::Grid::AxisId>(a)).values();
  const std::size_t i = static_cast<std::size_t>(std::upper_bound(v.begin(), v.end(), x) - v.begin());
  return std::min(i == 0 ? 0 : i - 1, v.size() - 2);
}

const std::vector<env::Position>& Points(const Fixture& f, bool path) { return path ? f.path_p : f.random_p; }
const std::vector<double>& Times(const Fixture& f, bool path) { return path ? f.path_t : f.random_t; }

const env::Grid& Pick(const Fixture& f, const benchmark::State& state) {
  return state.range(1) != 0 ? f.huge : f.grid;
}

void BM_Shoal_OneVariable(benchmark::State& state) {
  Fixture& f = Get();
  const env::Grid& grid = Pick(f, state);
  const bool path = state.range(0) != 0;
  const auto& p = Points(f, path);
  const auto& t = Times(f, path);
  env::Sampler sampler(grid);
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(path ? sampler.At(p[k], t[k], 0) : env::Interpolate(grid, p[k], t[k], 0));
    k = (k + 1) & (kQueries - 1);
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_Shoal_AllVariables(benchmark::State& state) {
  Fixture& f = Get();
  const env::Grid& grid = Pick(f, state);
  const bool path = state.range(0) != 0;
  const auto& p = Points(f, path);
  const auto& t = Times(f, path);
  env::Sampler sampler(grid);
  std::size_t k = 0;
  for (auto _ : state) {
    const env::Sample s = path ? sampler.At(p[k], t[k]) : env::Interpolate(grid, p[k], t[k]);
    benchmark::DoNotOptimize(s.values[0]);
    k = (k + 1) & (kQueries - 1);
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_Shoal_Batch(benchmark::State& state) {
  // InterpolateMany over groups of 64 random queries (prefetched corners).
  Fixture& f = Get();
  const env::Grid& grid = state.range(1) != 0 ? f.huge : f.grid;
  const bool all = state.range(0) != 0;
  constexpr std::size_t kGroup = 64;
  std::vector<env::Sample> samples(kGroup);
  std::vector<double> values(kGroup);
  std::size_t k = 0;
  for (auto _ : state) {
    if (all) {
      env::InterpolateMany(grid, &f.random_p[k], &f.random_t[k], kGroup, samples.data());
      benchmark::DoNotOptimize(samples[0].values[0]);
    } else {
      env::InterpolateMany(grid, &f.random_p[k], &f.random_t[k], kGroup, 0, values.data());
      benchmark::DoNotOptimize(values[0]);
    }
    k = (k + kGroup) & (kQueries - 1);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kGroup));
}

void BM_Floor_EightRandomLines(benchmark::State& state) {
  // The machine's floor for a random query: 8 independent reads at random
  // places of the same 1 GB (a 4-D cell touches at least 8 separate lines:
  // 4 depth/lat pairs x 2 time slices).
  Fixture& f = Get();
  const env::Grid& grid = state.range(0) != 0 ? f.huge : f.grid;
  const std::size_t n = grid.num_values();
  std::uint64_t x = 12345;
  double sum = 0.0;
  for (auto _ : state) {
    for (int j = 0; j < 8; ++j) {
      x = shoal::world::Mix64(x);
      sum += grid.data()[x % n];
    }
    benchmark::DoNotOptimize(sum);
  }
}

void BM_Floor_PipelinedRandomLines(benchmark::State& state) {
  // The machine's best case for random reads: one double from each of 64
  // random cache lines of the same 1 GB per iteration, every line prefetched
  // 32 reads ahead, so as many misses overlap as the core can hold. Reported
  // per line: a query can never cost less than (lines it needs) x this.
  // 16 corners x 5 doubles = 640 bytes = 10 lines at the very least for a
  // full sample in any layout; one variable needs 8 separate lines in this
  // layout (4 depth/lat pairs x 2 slices), 4 in the best one without copies.
  Fixture& f = Get();
  constexpr std::size_t kLines = 64, kAhead = 32;
  static const std::vector<std::size_t> at = [&] {  // random offsets, drawn before timing
    std::vector<std::size_t> v(kQueries + kAhead);
    std::uint64_t x = 987654321;
    for (std::size_t& o : v) o = (x = shoal::world::Mix64(x)) % f.grid.num_values();
    return v;
  }();
  const double* data = f.grid.data();
  std::size_t k = 0;
  double sum = 0.0;
  for (std::size_t j = 0; j < kAhead; ++j) __builtin_prefetch(data + at[j]);
  for (auto _ : state) {
    for (std::size_t j = k; j < k + kLines; ++j) {
      __builtin_prefetch(data + at[j + kAhead]);
      sum += data[at[j]];
    }
    k = (k + kLines) & (kQueries - 1);
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kLines));
  state.counters["ns_per_line"] =
      benchmark::Counter(static_cast<double>(state.iterations() * kLines), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_Shoal_LocalCell(benchmark::State& state) {
  // The vehicle side of the server protocol: interpolate in a held cell,
  // fetching a new cell (here from the grid directly) only on leaving it.
  Fixture& f = Get();
  std::size_t k = 0, fetches = 0;
  env::Cell cell = env::ExtractCell(f.grid, f.path_p[0], f.path_t[0]);
  for (auto _ : state) {
    if (!cell.Contains(f.path_p[k], f.path_t[k])) {
      cell = env::ExtractCell(f.grid, f.path_p[k], f.path_t[k]);
      ++fetches;
    }
    const env::Sample s = env::InterpolateCell(cell, f.path_p[k], f.path_t[k]);
    benchmark::DoNotOptimize(s.values[0]);
    k = (k + 1) & (kQueries - 1);
  }
  state.counters["cell_fetch_fraction"] = static_cast<double>(fetches) / static_cast<double>(state.iterations());
}

void BM_Naive_StdMap(benchmark::State& state) {
  Fixture& f = Get();
  const bool path = state.range(0) != 0;
  const auto& p = Points(f, path);
  const auto& t = Times(f, path);
  std::size_t k = 0;
  double out[kNv];
  for (auto _ : state) {
    NaiveQuery(f.grid, t[k], p[k], [&](int a, double x) { return MapFind(f, a, x); }, out);
    benchmark::DoNotOptimize(out[0]);
    k = (k + 1) & (kQueries - 1);
  }
}

void BM_Paper_BinarySearch(benchmark::State& state) {
  Fixture& f = Get();
  const bool path = state.range(0) != 0;
  const auto& p = Points(f, path);
  const auto& t = Times(f, path);
  std::size_t k = 0;
  double out[kNv];
  for (auto _ : state) {
    NaiveQuery(f.grid, t[k], p[k], [&](int a, double x) { return BinaryFind(f.grid, a, x); }, out);
    benchmark::DoNotOptimize(out[0]);
    k = (k + 1) & (kQueries - 1);
  }
}

// Transparent huge pages in use by this process (from /proc/self/smaps_rollup).
double AnonHugeGb() {
  std::FILE* f = std::fopen("/proc/self/smaps_rollup", "r");
  if (f == nullptr) return -1.0;
  char line[256];
  double kb = -1.0;
  while (std::fgets(line, sizeof line, f) != nullptr) {
    if (std::strncmp(line, "AnonHugePages:", 14) == 0) kb = std::atof(line + 14);
  }
  std::fclose(f);
  return kb / 1e6;
}

void BM_LoadBinary(benchmark::State& state) {
  Fixture& f = Get();
  // 0: map only (pages fault in on use); 1: MAP_POPULATE; 2: map, then read
  // one double of every 4 KiB page (everything resident and touched);
  // 3: huge-page copy.
  const int mode = static_cast<int>(state.range(0));
  for (auto _ : state) {
    const env::Grid g = env::MapBinary(f.path, {mode == 1, mode == 3});
    double sum = 0.0;
    if (mode == 2) {
      for (std::size_t i = 0; i < g.num_values(); i += 4096 / sizeof(double)) sum += g.data()[i];
    }
    benchmark::DoNotOptimize(sum);
    benchmark::DoNotOptimize(g.data());
  }
  state.counters["anon_huge_GB"] = AnonHugeGb();
  state.counters["file_GB"] = static_cast<double>(f.grid.num_values() * sizeof(double)) / 1e9;
  state.counters["write_s"] = f.write_s;
}

}  // namespace

// Arg 0 = random points, 1 = vehicle-like path.
// Second arg: 0 = file mapping, 1 = huge-page copy (MapOptions::huge_pages).
BENCHMARK(BM_Shoal_OneVariable)->ArgNames({"path", "huge"})->ArgsProduct({{0, 1}, {0, 1}});
BENCHMARK(BM_Shoal_AllVariables)->ArgNames({"path", "huge"})->ArgsProduct({{0, 1}, {0, 1}});
BENCHMARK(BM_Shoal_Batch)->ArgNames({"all", "huge"})->ArgsProduct({{0, 1}, {0, 1}});
BENCHMARK(BM_Shoal_LocalCell);
BENCHMARK(BM_Floor_EightRandomLines)->ArgName("huge")->Arg(0)->Arg(1);
BENCHMARK(BM_Floor_PipelinedRandomLines);
BENCHMARK(BM_Paper_BinarySearch)->ArgName("path")->Arg(0)->Arg(1);
BENCHMARK(BM_Naive_StdMap)->ArgName("path")->Arg(0)->Arg(1);
BENCHMARK(BM_LoadBinary)->ArgName("mode")->Arg(0)->Arg(1)->Arg(2)->Arg(3)->Unit(benchmark::kMillisecond)->Iterations(3);

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (g_fixture != nullptr) {
    std::remove(g_fixture->path.c_str());
    delete g_fixture;
  }
  return 0;
}
