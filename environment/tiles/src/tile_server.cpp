#include "shoal/tiles/tile_server.hpp"

#include <fstream>
#include <iterator>

#include "shoal/tiles/tile_wire.hpp"

namespace shoal::tiles {
namespace {

constexpr std::size_t kRecentFiles = 16;  // tiles kept in memory for repeated requests

std::vector<unsigned char> ReadFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw world::TileFormatError(path + ": cannot read tile file");
  return std::vector<unsigned char>(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

}  // namespace

TileServer::TileServer(runtime::Bus& bus, std::string index_dir, std::string run_id)
    : bus_(bus), dir_(std::move(index_dir)), run_id_(std::move(run_id)) {
  index_ = world::ReadTileIndex(dir_ + "/index.yaml");
  files_[{world::kIndexLevel, 0, 0}] = "index.yaml";
  for (const world::TileLevel& l : index_.levels) {
    for (const world::TileInfo& t : l.tiles) files_[{l.level, t.i, t.j}] = t.file;
  }
  bus_.Subscribe<shoal::tile_request_t>(kRequestChannel, [this](const shoal::tile_request_t& m, const std::string&) {
    if (m.run_id == run_id_) queue_.push_back(m);
  });
}

const std::vector<unsigned char>* TileServer::Bytes(const world::TileId& id) {
  auto it = recent_.find(id);
  if (it != recent_.end()) return &it->second;
  auto f = files_.find(id);
  if (f == files_.end()) return nullptr;
  if (recent_order_.size() >= kRecentFiles) {
    recent_.erase(recent_order_.front());
    recent_order_.pop_front();
  }
  recent_order_.push_back(id);
  return &(recent_[id] = ReadFile(dir_ + "/" + f->second));
}

void TileServer::Poll(runtime::WallClock::time_point) {
  while (!queue_.empty()) {
    const shoal::tile_request_t m = std::move(queue_.front());
    queue_.pop_front();
    ++stats_.requests;
    auto last = last_seq_.find(m.sender);
    if (last != last_seq_.end() && m.seq <= last->second) {
      ++stats_.duplicates;
      continue;
    }
    last_seq_[m.sender] = m.seq;
    const world::TileChunkRequest r = FromWire(m);
    const std::vector<unsigned char>* bytes = Bytes(r.id);
    if (!bytes) {
      ++stats_.unknown;
      continue;
    }
    const int count = world::ChunkCount(bytes->size());
    std::vector<int> chunks = r.chunks;
    if (chunks.empty()) {
      for (int k = 0; k < count; ++k) chunks.push_back(k);
    }
    const std::string channel = TileChannel(m.sender);
    for (int k : chunks) {
      if (k < 0 || k >= count) continue;
      const world::TileChunk c = world::MakeChunk(r.id, bytes->data(), bytes->size(), k);
      bus_.Publish(channel, ToWire(c, m.utime, run_id_, name_, seq_++));
      ++stats_.chunks_sent;
      stats_.bytes_sent += c.data.size();
    }
  }
}

}  // namespace shoal::tiles
