#include "shoal/acoustics/node_setup.hpp"

#include <cmath>
#include <map>

#include "shoal/acoustics/config.hpp"

namespace shoal::acoustics {
namespace {

bool IsChannelFault(const std::string& kind) {
  for (const char* k : kAcousticsFaultKinds) {
    if (kind == k) return true;
  }
  return false;
}

[[noreturn]] void FailFault(const runtime::Scenario& s, const runtime::FaultSpec& f, const std::string& reason) {
  throw runtime::ConfigError(s.file + ":" + std::to_string(f.line) + ": faults: " + f.kind + " for vehicle '" +
                             f.vehicle + "': " + reason);
}

// T and S of a profile at a depth: linear between samples, held beyond (as SoundSpeed reads it).
TsSample ProfileAt(const std::vector<TsSample>& profile, double depth_m) {
  TsSample out{depth_m, profile.front().temperature_degc, profile.front().salinity_psu};
  if (depth_m <= profile.front().depth_m) return out;
  for (std::size_t i = 1; i < profile.size(); ++i) {
    const TsSample& a = profile[i - 1];
    const TsSample& b = profile[i];
    if (depth_m <= b.depth_m) {
      const double u = (depth_m - a.depth_m) / (b.depth_m - a.depth_m);
      out.temperature_degc = a.temperature_degc + u * (b.temperature_degc - a.temperature_degc);
      out.salinity_psu = a.salinity_psu + u * (b.salinity_psu - a.salinity_psu);
      return out;
    }
  }
  out.temperature_degc = profile.back().temperature_degc;
  out.salinity_psu = profile.back().salinity_psu;
  return out;
}

}  // namespace

AcousticsSetup LoadAcousticsSetup(const runtime::Scenario& s) {
  AcousticsSetup out;
  if (auto section = s.root.OptionalChild("acoustics")) out.channel = LoadChannelParams(*section);
  std::map<std::string, std::size_t> by_name;
  std::map<std::int32_t, std::string> by_address;
  if (auto list = s.root.OptionalChild("vehicles")) {
    // The vehicle node owns the other keys of a vehicle; only name and modem are read here.
    for (const runtime::ConfigNode& v : list->Items()) {
      v.RequireMap();
      VehicleAcoustics va;
      va.name = v.String("name");
      if (va.name.empty()) v.Fail("name", "must not be empty");
      if (!by_name.emplace(va.name, out.vehicles.size()).second) v.Fail("name", "duplicate vehicle name '" + va.name + "'");
      if (auto m = v.OptionalChild("modem")) {
        va.has_modem = true;
        va.modem = LoadModemParams(*m);
        const auto [it, fresh] = by_address.emplace(va.modem.address, va.name);
        if (!fresh) {
          m->Fail("address", "modem address " + std::to_string(va.modem.address) + " is already used by vehicle '" +
                                 it->second + "'");
        }
      }
      out.vehicles.push_back(std::move(va));
    }
  }
  for (const runtime::FaultSpec& f : s.faults) {
    if (!IsChannelFault(f.kind)) continue;
    auto it = by_name.find(f.vehicle);
    if (it == by_name.end()) FailFault(s, f, "no such vehicle in the scenario");
    if (!out.vehicles[it->second].has_modem) FailFault(s, f, "the vehicle has no modem");
    out.faults.push_back(f);  // s.faults is already in time order (stable)
  }
  return out;
}

std::vector<std::string> ValidateAcousticsSection(const runtime::Scenario& s) {
  std::vector<std::string> names;
  for (const VehicleAcoustics& v : LoadAcousticsSetup(s).vehicles) {
    if (v.has_modem) names.push_back(v.name);
  }
  return names;
}

SoundSpeedParams SoundSpeedFromVehicles(const SoundSpeedParams& scenario, const std::vector<TsSample>& reported) {
  if (scenario.model != SoundSpeedModel::kMackenzie || scenario.profile.empty()) return scenario;
  std::vector<TsSample> points;
  for (TsSample r : reported) {
    if (!std::isfinite(r.depth_m)) continue;
    const TsSample fallback = ProfileAt(scenario.profile, r.depth_m);
    if (!std::isfinite(r.temperature_degc)) r.temperature_degc = fallback.temperature_degc;
    if (!std::isfinite(r.salinity_psu)) r.salinity_psu = fallback.salinity_psu;
    points.push_back(r);
  }
  SoundSpeedParams out = scenario;
  auto profile = ProfileFromPoints(std::move(points));
  if (!profile.empty()) out.profile = std::move(profile);
  return out;
}

}  // namespace shoal::acoustics
