#pragma once
// Benchmark fixture shared by the world benchmarks: a row of `count` square
// tiles along east (i = 0) at the given size, resolution and overlap, with
// node depths from depth_m(row, global_east_node), written once into a
// temporary folder (kept between runs when the files already match).
#include <cmath>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "shoal/world/tile_format.hpp"

namespace shoal::world::bench {

inline std::string WriteTileRow(const std::string& name, const Geodetic& origin, double size_m, double res_m,
                                double overlap_m, int count,
                                const std::function<double(int row, std::int64_t east_node)>& depth_m) {
  const auto dir = std::filesystem::temp_directory_path() / ("shoal_bench_" + name);
  std::filesystem::create_directories(dir);
  TileIndex index;
  index.origin = origin;
  TileLevel l;
  l.resolution_m = res_m;
  l.tile_size_m = size_m;
  l.overlap_m = overlap_m;
  l.nodes_per_side = static_cast<int>(std::lround(size_m / res_m)) + 1;
  l.step_nodes = static_cast<int>(std::lround((size_m - overlap_m) / res_m));
  l.i_min = l.i_max = 0;
  l.j_min = 0;
  l.j_max = count - 1;
  l.source = "benchmark plane";
  l.built_by = "shoal benchmarks";
  const int n = l.nodes_per_side;
  std::vector<float> nodes(static_cast<std::size_t>(n) * n);
  for (int j = 0; j < count; ++j) {
    const std::int64_t ge0 = static_cast<std::int64_t>(j) * l.step_nodes;
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c) nodes[static_cast<std::size_t>(r) * n + c] = static_cast<float>(depth_m(r, ge0 + c));
    const TileHeader h = MakeTileHeader(0, 0, j, n, n, 0, ge0, res_m, nodes);
    TileInfo t;
    t.i = 0;
    t.j = j;
    t.file = "t" + std::to_string(j) + ".shtile";
    t.bytes = sizeof(TileHeader) + h.payload_bytes;
    t.min_depth_m = h.min_depth_m;
    t.max_depth_m = h.max_depth_m;
    const auto path = dir / t.file;
    if (!std::filesystem::exists(path) || std::filesystem::file_size(path) != t.bytes) WriteTile(path.string(), h, nodes);
    l.tiles.push_back(t);
  }
  index.levels.push_back(l);
  WriteTileIndex((dir / "index.yaml").string(), index);
  return dir.string();
}

}  // namespace shoal::world::bench
