#pragma once
// Where tiles come from: files now, the environment server over LCM later.
// A TileSource loads ONE tile described by its index entry; the cache checks
// the loaded header against the index whatever the source.
#include <memory>
#include <string>

#include "shoal/world/tile_format.hpp"

namespace shoal::world {

class TileSource {
 public:
  virtual ~TileSource() = default;
  // Must be safe to call concurrently (the cache's loader thread uses it).
  // Throws TileFormatError (or another std::exception) naming the tile.
  virtual std::unique_ptr<Tile> Load(const TileLevel& level, const TileInfo& info) const = 0;
};

// Tiles mmap-ed from a directory written by the tiler.
class FileTileSource final : public TileSource {
 public:
  explicit FileTileSource(std::string dir) : dir_(std::move(dir)) {}
  const std::string& dir() const { return dir_; }
  TileIndex ReadIndex() const { return ReadTileIndex(dir_ + "/index.yaml"); }
  std::unique_ptr<Tile> Load(const TileLevel&, const TileInfo& info) const override {
    return Tile::Read(dir_ + "/" + info.file);
  }

 private:
  std::string dir_;
};

}  // namespace shoal::world
