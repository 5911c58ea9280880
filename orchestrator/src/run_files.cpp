#include "shoal/runtime/run_files.hpp"

#include <shoal/file_request_t.hpp>
#include <stdlib.h>
#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "shoal/runtime/bus.hpp"

namespace shoal::runtime {
namespace fs = std::filesystem;

namespace {

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path + ": cannot read it");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The private folder of this process's bundle, removed at exit.
struct PrivateFolder {
  std::string path;
  ~PrivateFolder() {
    std::error_code ec;
    if (!path.empty()) fs::remove_all(path, ec);
  }
};

// A bundle name is a relative path that stays inside the folder.
bool SafeName(const std::string& name) {
  const fs::path p(name);
  if (name.empty() || p.is_absolute()) return false;
  for (const auto& part : p) {
    if (part == "..") return false;
  }
  return true;
}

}  // namespace

shoal::run_files_t MakeRunFiles(const Scenario& s, const std::string& run_id) {
  YAML::Node root = YAML::LoadFile(s.file);
  root["name"] = s.name;  // the default (the file's stem) would change with the bundle's file name
  shoal::run_files_t f{};
  f.run_id = run_id;
  f.sender = "launcher";
  f.names.push_back("scenario.yaml");
  f.contents.emplace_back();
  if (root["vehicles"] && root["vehicles"].IsSequence()) {
    for (YAML::Node v : root["vehicles"]) {
      if (!v["model"] || !v["name"]) continue;
      const std::string name = "models/" + v["name"].as<std::string>() + ".yaml";
      f.names.push_back(name);
      f.contents.push_back(ReadAll(s.Resolve(v["model"].as<std::string>())));
      v["model"] = name;
    }
  }
  if (YAML::Node w = root["world"]) {
    for (const char* key : {"ocean_data", "bathymetry"}) {
      if (w[key] && w[key].IsScalar() && !w[key].Scalar().empty()) {
        w[key] = fs::absolute(s.Resolve(w[key].Scalar())).lexically_normal().string();
      }
    }
  }
  YAML::Emitter out;
  out << root;
  f.contents[0] = std::string(out.c_str()) + "\n";
  f.n_files = static_cast<std::int32_t>(f.names.size());
  return f;
}

Scenario LoadNodeScenario(const Args& a) {
  if (!a.Has("scenario-from-run")) return LoadScenario(a.Get("scenario"));
  BusConfig c = BusConfigFromArgs(a);
  c.run_id = a.Get("run-id");
  if (c.run_id.empty()) throw std::invalid_argument("--scenario-from-run needs --run-id");
  const std::string me = a.Get("name", a.Get("vehicle", "node"));
  std::optional<shoal::run_files_t> got;
  {
    Bus bus(c);
    bus.Subscribe<shoal::run_files_t>("SHOAL_FILES", [&](const shoal::run_files_t& f, const std::string&) {
      if (!got) got = f;
    });
    shoal::file_request_t req{};
    req.run_id = c.run_id;
    req.sender = me;
    const auto end = WallClock::now() + std::chrono::seconds(10);
    while (!got && WallClock::now() < end) {
      bus.Publish("SHOAL_FILES_REQUEST", req);
      ++req.seq;
      const auto next = WallClock::now() + std::chrono::milliseconds(100);
      while (!got && WallClock::now() < next) bus.HandleUntil(next);
    }
  }
  if (!got) {
    throw std::runtime_error("no answer from the launcher to SHOAL_FILES_REQUEST within 10 s (its multicast does "
                             "not reach this host, or the run is gone)");
  }
  if (got->n_files < 1 || got->names.size() != got->contents.size()) throw std::runtime_error("SHOAL_FILES: malformed");
  static PrivateFolder folder;
  const char* tmp = std::getenv("TMPDIR");
  std::string tmpl = std::string(tmp && *tmp ? tmp : "/tmp") + "/shoal-files-XXXXXX";
  if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("cannot create a folder for the run's files: " + tmpl);
  folder.path = tmpl;
  for (std::size_t i = 0; i < got->names.size(); ++i) {
    if (!SafeName(got->names[i])) throw std::runtime_error("SHOAL_FILES: unsafe name '" + got->names[i] + "'");
    const fs::path p = fs::path(folder.path) / got->names[i];
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << got->contents[i];
  }
  return LoadScenario(folder.path + "/" + got->names[0]);
}

}  // namespace shoal::runtime
