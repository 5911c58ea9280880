#include "shoal/tiles/tile_wire.hpp"

namespace shoal::tiles {

world::TileChunk FromWire(const shoal::tile_t& m) {
  world::TileChunk c;
  c.id = {m.level, m.tile_i, m.tile_j};
  c.total_bytes = m.total_bytes;
  c.chunk_index = m.chunk_index;
  c.chunk_count = m.chunk_count;
  c.offset_bytes = m.offset_bytes;
  c.data.assign(m.data.begin(), m.data.end());
  return c;
}

shoal::tile_t ToWire(const world::TileChunk& c, std::int64_t utime, const std::string& run_id,
                     const std::string& sender, std::int64_t seq) {
  shoal::tile_t m{};
  m.utime = utime;
  m.run_id = run_id;
  m.sender = sender;
  m.seq = seq;
  m.level = c.id.level;
  m.tile_i = c.id.i;
  m.tile_j = c.id.j;
  m.total_bytes = c.total_bytes;
  m.chunk_index = c.chunk_index;
  m.chunk_count = c.chunk_count;
  m.offset_bytes = c.offset_bytes;
  m.data.assign(c.data.begin(), c.data.end());
  m.n_bytes = static_cast<std::int32_t>(m.data.size());
  return m;
}

world::TileChunkRequest FromWire(const shoal::tile_request_t& m) {
  world::TileChunkRequest r;
  r.id = {m.level, m.tile_i, m.tile_j};
  r.chunks.assign(m.chunks.begin(), m.chunks.end());
  return r;
}

shoal::tile_request_t ToWire(const world::TileChunkRequest& r, std::int64_t utime, const std::string& run_id,
                             const std::string& sender, std::int64_t seq) {
  shoal::tile_request_t m{};
  m.utime = utime;
  m.run_id = run_id;
  m.sender = sender;
  m.seq = seq;
  m.level = r.id.level;
  m.tile_i = r.id.i;
  m.tile_j = r.id.j;
  m.chunks.assign(r.chunks.begin(), r.chunks.end());
  m.n_chunks = static_cast<std::int32_t>(m.chunks.size());
  return m;
}

}  // namespace shoal::tiles
