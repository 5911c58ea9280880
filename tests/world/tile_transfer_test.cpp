// Tiles from an asynchronous source: Want/Offer on the cache (no tile source),
// and the chunk bookkeeping of TileFetcher (loss, duplicates, resends).
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <iterator>

#include "bathy_fixtures.hpp"
#include "shoal/world/tile_transfer.hpp"
#include "shoal/world/tiled_seabed.hpp"
#include "shoal/world/tiler.hpp"

namespace shoal::world {
namespace {

using testing::MakeSurfaceDemUtm10;
using testing::TempDir;
using Clock = TileFetcher::Clock;

const Geodetic kOrigin{36.80, -121.90, 0.0};

const std::string& Tiles() {
  static const std::string dir = [] {
    const std::string d = TempDir("transfer_tiles");
    const Dem dem = MakeSurfaceDemUtm10(LocalFrame(kOrigin), -100, 300, -100, 1300, 10.0,
                                        [](double n, double e) { return 50.0 + 0.01 * n + 0.02 * e; });
    TilerOptions o;
    o.tile_size_m = 500;
    o.resolution_m = 2;  // 251 x 251 nodes: 252 KB per tile, 5 chunks
    o.overlap_m = 100;
    o.out_dir = d;
    o.origin = kOrigin;
    BuildTiles(dem, o);
    return d;
  }();
  return dir;
}

std::vector<unsigned char> FileBytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

TEST(TileTransfer, ChunksReassembleToTheFileAndSurviveLossAndDuplicates) {
  const TileIndex index = ReadTileIndex(Tiles() + "/index.yaml");
  const TileInfo& t = index.levels.at(0).tiles.at(0);
  const std::vector<unsigned char> file = FileBytes(Tiles() + "/" + t.file);
  const TileId id{0, t.i, t.j};
  const int n = ChunkCount(file.size());
  ASSERT_GT(n, 2);

  const auto resend = std::chrono::milliseconds(10);
  TileFetcher f(resend);
  f.Need(id);
  const Clock::time_point t0{};
  auto due = f.Due(t0);
  ASSERT_EQ(due.size(), 1u);
  EXPECT_TRUE(due[0].chunks.empty());  // size unknown: ask for everything
  EXPECT_TRUE(f.Due(t0 + resend / 2).empty());  // not again before the timeout

  // Chunk 1 is lost, chunk 0 arrives twice, a stranger's chunk is dropped.
  for (int k = 0; k < n; ++k) {
    if (k != 1) f.Receive(MakeChunk(id, file.data(), file.size(), k));
  }
  f.Receive(MakeChunk(id, file.data(), file.size(), 0));
  f.Receive(MakeChunk({0, 99, 99}, file.data(), file.size(), 0));
  EXPECT_EQ(f.chunks_dropped(), 2u);
  EXPECT_TRUE(f.TakeComplete().empty());

  due = f.Due(t0 + resend);
  ASSERT_EQ(due.size(), 1u);
  EXPECT_EQ(due[0].chunks, std::vector<int>{1});  // only what is missing
  EXPECT_EQ(f.resends(), 1u);
  f.Receive(MakeChunk(id, file.data(), file.size(), 1));
  auto done = f.TakeComplete();
  ASSERT_EQ(done.size(), 1u);
  EXPECT_EQ(done[0].second, file);
  EXPECT_FALSE(f.InFlight(id));
  EXPECT_NO_THROW(Tile::FromBytes(std::move(done[0].second), "received"));
}

TEST(TileTransfer, ChunkThatDisagreesAboutTheSizeIsDropped) {
  TileFetcher f(std::chrono::milliseconds(10));
  const TileId id{0, 0, 0};
  f.Need(id);
  std::vector<unsigned char> a(130000, 1), b(140000, 2);
  f.Receive(MakeChunk(id, a.data(), a.size(), 0));
  f.Receive(MakeChunk(id, b.data(), b.size(), 1));  // another file's size
  EXPECT_EQ(f.chunks_dropped(), 1u);
  EXPECT_THROW(MakeChunk(id, a.data(), a.size(), 3), std::out_of_range);
}

// The same queries answered from files and from tiles offered in any order
// (an asynchronous source without files) are bit-identical.
TEST(TileTransfer, OfferedTilesGiveBitIdenticalResultsToFiles) {
  auto files = std::make_shared<FileTileSource>(Tiles());
  const TileIndex index = files->ReadIndex();
  TiledSeabed from_files(index, files, kOrigin);
  TiledSeabed offered(index, nullptr, kOrigin);

  std::vector<double> a, b;
  for (double e = 0.0; e <= 1200.0; e += 3.1) {
    from_files.Ensure(50.0, e, 50.0);
    if (!offered.Covers(50.0, e, 50.0)) {
      EXPECT_THROW(offered.Ensure(50.0, e, 50.0), TileNotResident);
      auto missing = offered.Want(50.0, e, 50.0);
      ASSERT_FALSE(missing.empty());
      for (auto it = missing.rbegin(); it != missing.rend(); ++it) {  // arrival order reversed
        EXPECT_TRUE(offered.Offer(Tile::FromBytes(FileBytes(Tiles() + "/" + it->info->file), it->info->file)));
      }
      ASSERT_TRUE(offered.Covers(50.0, e, 50.0));
    }
    offered.Ensure(50.0, e, 50.0);
    for (TiledSeabed* s : {&from_files, &offered}) {
      auto& out = s == &from_files ? a : b;
      out.push_back(s->DepthAt(50.0, e));
      out.push_back(s->RayRange({50.0, e, 20.0}, Eigen::Vector3d(0.3, 0.4, 0.866).normalized(), 80.0).value_or(-1));
    }
  }
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
  EXPECT_GT(offered.cache().stats().offered, 2u);
  EXPECT_GT(offered.cache().stats().evictions, 0u);  // tiles behind were released
}

TEST(TileTransfer, UnwantedOrForeignTilesAreNotInstalled) {
  const TileIndex index = ReadTileIndex(Tiles() + "/index.yaml");
  TiledSeabed s(index, nullptr, kOrigin);
  const TileInfo& t = index.levels.at(0).tiles.back();
  // Nobody asked for it: dropped.
  EXPECT_FALSE(s.Offer(Tile::FromBytes(FileBytes(Tiles() + "/" + t.file), t.file)));
  EXPECT_EQ(s.cache().stats().resident_tiles, 0u);
  // A tile whose header names a tile the index lacks: an error naming it.
  std::vector<unsigned char> bytes = FileBytes(Tiles() + "/" + t.file);
  TileHeader h;
  std::memcpy(&h, bytes.data(), sizeof h);
  h.tile_i = 77;
  std::memcpy(bytes.data(), &h, sizeof h);
  try {
    s.Offer(Tile::FromBytes(bytes, "forged"));
    FAIL() << "no error";
  } catch (const TileFormatError& e) {
    EXPECT_NE(std::string(e.what()).find("forged"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not in the tile index"), std::string::npos) << e.what();
  }
}

TEST(TileTransfer, PrefetchPathListsTheTilesToFetchAheadWithinTheBound) {
  const TileIndex index = ReadTileIndex(Tiles() + "/index.yaml");
  TiledSeabed s(index, nullptr, kOrigin);
  s.Prefetch(50.0, 0.0, 0.0, 2.0, 600.0, 50.0);  // 1200 m east
  const auto ahead = s.MissingOnPath();
  EXPECT_GE(ahead.size(), 3u);
  EXPECT_LE(ahead.front().key.j, 0);  // nearest first: the tiles under the start come first
  EXPECT_GT(ahead.back().key.j, 2);
  TileCacheParams tight;
  tight.max_resident_bytes = 2 * index.levels.at(0).tiles.at(0).bytes;
  TiledSeabed bounded(index, nullptr, kOrigin, tight);
  bounded.Prefetch(50.0, 0.0, 0.0, 2.0, 600.0, 50.0);
  EXPECT_EQ(bounded.MissingOnPath().size(), 2u);
}

TEST(TileTransfer, IndexTextParsesLikeTheFile) {
  const std::vector<unsigned char> bytes = FileBytes(Tiles() + "/index.yaml");
  const TileIndex a = ReadTileIndex(Tiles() + "/index.yaml");
  const TileIndex b = ParseTileIndex(std::string(bytes.begin(), bytes.end()), "received index");
  ASSERT_EQ(a.levels.size(), b.levels.size());
  EXPECT_EQ(a.levels[0].tiles.size(), b.levels[0].tiles.size());
  EXPECT_EQ(a.origin.lat_deg, b.origin.lat_deg);
  EXPECT_THROW(ParseTileIndex("format: other\n", "received index"), TileFormatError);
}

}  // namespace
}  // namespace shoal::world
