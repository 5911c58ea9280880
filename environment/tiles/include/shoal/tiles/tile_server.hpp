#pragma once
// Serves the tiles of a tile index over LCM, inside the environment server
// process (or any process with the tile files): a vehicle on a machine
// without them asks on TILES.REQUEST (tile_request_t) and receives the
// tile's .shtile bytes in chunks of world::kTileChunkBytes on <sender>.TILE
// (tile_t). The pseudo tile (world::kIndexLevel, 0, 0) is the index.yaml.
//
// Handlers only queue; Poll() answers. A request is answered every time it
// arrives with a new (sender, seq): that is how a requester recovers lost
// chunks (it asks again for the missing ones after its resend timeout).
// Duplicated requests (same sender and seq) are answered once. Requests of
// another run_id are ignored. Unknown tiles are answered with nothing (and
// counted): the requester's tile index says what exists.
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <shoal/tile_request_t.hpp>

#include "shoal/runtime/bus.hpp"
#include "shoal/runtime/participant.hpp"
#include "shoal/world/tile_format.hpp"
#include "shoal/world/tile_transfer.hpp"

namespace shoal::tiles {

struct TileServerStats {
  std::uint64_t requests{0};
  std::uint64_t duplicates{0};
  std::uint64_t unknown{0};
  std::uint64_t chunks_sent{0};
  std::uint64_t bytes_sent{0};
};

class TileServer {
 public:
  // Reads <index_dir>/index.yaml (world::TileFormatError if it is bad).
  TileServer(runtime::Bus& bus, std::string index_dir, std::string run_id);
  // Answers the requests queued since the last call.
  void Poll(runtime::WallClock::time_point now);
  const TileServerStats& stats() const { return stats_; }
  const world::TileIndex& index() const { return index_; }

 private:
  // The bytes of a tile file (or the index), read once and kept (a few recent ones).
  const std::vector<unsigned char>* Bytes(const world::TileId& id);

  runtime::Bus& bus_;
  std::string dir_;
  std::string run_id_;
  std::string name_{"tiles"};
  world::TileIndex index_;
  std::map<world::TileId, std::string> files_;
  std::deque<shoal::tile_request_t> queue_;
  std::map<std::string, std::int64_t> last_seq_;  // per sender: highest seq answered
  std::map<world::TileId, std::vector<unsigned char>> recent_;
  std::deque<world::TileId> recent_order_;
  std::int64_t seq_{0};
  TileServerStats stats_;
};

}  // namespace shoal::tiles
