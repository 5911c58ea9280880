#include "shoal/environment/environment_node.hpp"

#include <sys/stat.h>

#include <cstring>
#include <fstream>
#include <iostream>

#include <shoal/env_cell_t.hpp>
#include <shoal/env_pointcloud_t.hpp>

#include "shoal/environment/binary_format.hpp"
#include "shoal/environment/error.hpp"
#include "shoal/environment/loaders.hpp"
#include "shoal/environment/protocol.hpp"
#include "shoal/world/random.hpp"

namespace shoal::environment {
namespace {

std::string OceanDataPath(const runtime::Scenario& s) {
  if (s.world.ocean_data.empty()) {
    throw EnvironmentError(s.file + ": world.ocean_data is empty; the environment server has nothing to serve");
  }
  return s.Resolve(s.world.ocean_data);
}

std::uint64_t Fingerprint(const Grid& g) {
  std::uint64_t h = world::HashName("environment");
  for (int a = 0; a < 4; ++a) {
    const Axis& ax = g.axis(static_cast<Grid::AxisId>(a));
    h = world::Mix64(h ^ ax.size());
    h = world::Mix64(h ^ world::Bits(ax.front()));
    h = world::Mix64(h ^ world::Bits(ax.back()));
  }
  for (const VariableInfo& v : g.variables()) h = world::Mix64(h ^ world::HashName(v.name));
  return h;
}

}  // namespace

bool TransparentHugePagesAvailable() {
  std::ifstream in("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string line;
  std::getline(in, line);
  // e.g. "always [madvise] never": anything but "[never]" honours MADV_HUGEPAGE.
  return !line.empty() && line.find("[never]") == std::string::npos;
}

Grid LoadServedData(const std::string& path, std::uint64_t huge_page_min_bytes) {
  if (DetectFormat(path) == DataFormat::kShoalBinary && huge_page_min_bytes > 0) {
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0 && static_cast<std::uint64_t>(st.st_size) >= huge_page_min_bytes &&
        TransparentHugePagesAvailable()) {
      MapOptions o;
      o.huge_pages = true;
      return MapBinary(path, o);
    }
  }
  return LoadOceanData(path);
}

EnvironmentNode::EnvironmentNode(runtime::Bus& bus, const runtime::Scenario& scenario, std::string run_id,
                                 runtime::ProtocolTiming timing)
    : EnvironmentNode(bus, LoadServedData(OceanDataPath(scenario)), OceanDataPath(scenario), std::move(run_id),
                      timing) {}

EnvironmentNode::EnvironmentNode(runtime::Bus& bus, Grid grid, std::string dataset, std::string run_id,
                                 runtime::ProtocolTiming timing)
    : bus_(bus),
      grid_(std::move(grid)),
      dataset_(std::move(dataset)),
      run_id_(std::move(run_id)),
      participant_(bus, kServerName, "environment", run_id_, timing),
      fingerprint_(Fingerprint(grid_)) {
  Start();
}

void EnvironmentNode::Start() {
  participant_.OnWindow([this](const runtime::Window&) { participant_.Finish(-1, fingerprint_); });
  bus_.Subscribe<shoal::env_request_t>(kRequestChannel, [this](const shoal::env_request_t& r, const std::string&) {
    HandleRequest(r);
  });
  bus_.Subscribe<shoal::env_pointcloud_request_t>(
      kPointCloudRequestChannel,
      [this](const shoal::env_pointcloud_request_t& r, const std::string&) { HandlePointCloudRequest(r); });
}

bool EnvironmentNode::OurRun(const std::string& run_id, const std::string& sender) {
  if (run_id == run_id_) return true;
  ++stats_.foreign_run;
  if (warned_runs_.insert(run_id).second) {
    std::cerr << "shoal-environment: ignoring requests of unknown run '" << run_id << "' (from '" << sender
              << "'); serving run '" << run_id_ << "'\n";
  }
  return false;
}

void EnvironmentNode::HandleRequest(const shoal::env_request_t& r) {
  if (!OurRun(r.run_id, r.sender) || r.sender.empty()) return;
  ++stats_.requests;
  const Position p{r.lat_deg, r.lon_deg, r.depth_m};
  const Cell cell = ExtractCell(grid_, p, DataTime_s(r.utime));
  shoal::env_cell_t m{};
  m.utime = r.utime;
  m.run_id = run_id_;
  m.sender = kServerName;
  m.request_id = r.request_id;
  m.lat_deg = r.lat_deg;
  m.lon_deg = r.lon_deg;
  m.depth_m = r.depth_m;
  m.dataset = dataset_;
  FillCellMessage(cell, grid_.variables(), &m);
  bus_.Publish(ReplyChannel(r.sender), m);
  ++stats_.cells_sent;
}

void EnvironmentNode::HandlePointCloudRequest(const shoal::env_pointcloud_request_t& r) {
  if (!OurRun(r.run_id, r.sender)) return;
  shoal::env_pointcloud_t m{};
  m.utime = r.utime;
  m.run_id = run_id_;
  m.sender = kServerName;
  m.requester = r.sender;
  m.request_id = r.request_id;
  FillPointCloud(grid_, r.variable, DataTime_s(r.utime), r.max_points, &m);
  std::vector<shoal::env_pointcloud_t> pages = PointCloudPages(m);
  if (r.single_page && (r.page < 0 || r.page >= static_cast<std::int32_t>(pages.size()))) {
    // A page that does not exist: say so, on one page.
    m.error = "page " + std::to_string(r.page) + " does not exist: the cloud has " + std::to_string(pages.size()) +
              " pages";
    m.lat_deg.clear();
    m.lon_deg.clear();
    m.depth_m.clear();
    m.value.clear();
    m.num_points = 0;
    pages = PointCloudPages(m);
  }
  for (const auto& p : pages) {
    if (!r.single_page || p.page == r.page || !m.error.empty()) bus_.Publish(kPointCloudChannel, p);
  }
  ++stats_.point_clouds;
}

void EnvironmentNode::Poll(runtime::WallClock::time_point now) { participant_.Poll(now); }

}  // namespace shoal::environment
