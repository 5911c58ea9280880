#pragma once
// tile_t / tile_request_t <-> the pure transfer types of world/tile_transfer.hpp.
#include <shoal/tile_request_t.hpp>
#include <shoal/tile_t.hpp>

#include "shoal/world/tile_transfer.hpp"

namespace shoal::tiles {

inline constexpr char kRequestChannel[] = "TILES.REQUEST";
// The channel a requester receives its tiles on.
inline std::string TileChannel(const std::string& requester) { return requester + ".TILE"; }

world::TileChunk FromWire(const shoal::tile_t& m);
shoal::tile_t ToWire(const world::TileChunk& c, std::int64_t utime, const std::string& run_id,
                     const std::string& sender, std::int64_t seq);
world::TileChunkRequest FromWire(const shoal::tile_request_t& m);
shoal::tile_request_t ToWire(const world::TileChunkRequest& r, std::int64_t utime, const std::string& run_id,
                             const std::string& sender, std::int64_t seq);

}  // namespace shoal::tiles
