// Seabed contact over tiled bathymetry: a vehicle pitched down at full thrust
// stops on the seabed, on level ground and on a 30 % slope, at 20 and 50 ms
// substeps; the hull never tunnels below the surface.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "../world/bathy_fixtures.hpp"
#include "shoal/vehicle/model_loader.hpp"
#include "shoal/vehicle/vehicle_sim.hpp"
#include "shoal/world/tiled_seabed.hpp"
#include "shoal/world/tiler.hpp"

namespace shoal {
namespace {

const world::Geodetic kOrigin{36.8, -121.9, 0.0};
const std::string kModel = SHOAL_SOURCE_DIR "/vehicle/models/tethys.yaml";

struct Ground {
  const char* name;
  double slope;  // depth change per metre east (negative: the seabed rises ahead)
  double Depth(double, double e) const { return 40.0 + slope * e; }
};

std::unique_ptr<world::TiledSeabed> Tiles(const Ground& g) {
  const std::string dir = world::testing::TempDir(std::string("seabed_contact_") + g.name);
  const world::Dem dem = world::testing::MakeSurfaceDemUtm10(world::LocalFrame(kOrigin), -60, 60, -60, 120, 5.0,
                                                             [&](double n, double e) { return g.Depth(n, e); });
  world::TilerOptions o;
  o.tile_size_m = 100;
  o.resolution_m = 1;
  o.overlap_m = 20;
  o.out_dir = dir;
  o.origin = kOrigin;
  world::BuildTiles(dem, o);
  auto src = std::make_shared<world::FileTileSource>(dir);
  return std::make_unique<world::TiledSeabed>(src->ReadIndex(), src, kOrigin);
}

struct Result {
  double worst_penetration_m{0.0};  // normal distance of the hull below the seabed, m
  double final_clearance_m{0.0};    // lowest hull point's normal distance above the seabed at the end, m
  double final_descent_mps{0.0};    // NED vertical speed at the end, m/s
};

Result Dive(const Ground& g, double dt_s) {
  auto seabed = Tiles(g);
  const vehicle::VehicleParams params = vehicle::LoadVehicleModel(kModel);
  vehicle::InitialState init;
  init.p_ned_m = {0.0, 0.0, 32.0};      // 8 m above the seabed
  init.rpy_rad = {0.0, -0.5, M_PI / 2};  // nose 29 deg down, heading east (upslope when slope < 0)
  vehicle::VehicleSim sim(params, init);
  sim.SetSeabed(seabed.get());
  vehicle::ActuatorCommand cmd;
  cmd.prop_omega_radps = params.propeller.max_omega_radps;  // full thrust
  cmd.elevator_rad = 0.26;                                  // full nose down
  const double r = 0.5 * params.rigid_body.hull_diameter_m;
  const double half = 0.5 * params.rigid_body.hull_length_m - r;
  const double cos_slope = 1.0 / std::hypot(1.0, g.slope);
  Result out;
  double clearance = 0.0;
  for (double t = 0.0; t < 60.0; t += dt_s) {
    const auto p = sim.truth().p_ned_m;
    seabed->Ensure(p.x(), p.y(), 20.0);
    sim.Step(cmd, vehicle::WaterSample{}, dt_s);
    const vehicle::TruthState s = sim.truth();
    clearance = 1e9;
    for (int k = 0; k <= 10; ++k) {
      const Eigen::Vector3d q = s.p_ned_m + s.r_ned_from_body * Eigen::Vector3d(-half + 2.0 * half * k / 10, 0, 0);
      clearance = std::min(clearance, (g.Depth(q.x(), q.y()) - q.z()) * cos_slope - r);
    }
    out.worst_penetration_m = std::max(out.worst_penetration_m, -clearance);
  }
  out.final_clearance_m = clearance;
  out.final_descent_mps = (sim.truth().r_ned_from_body * sim.truth().v_body_mps).z();
  return out;
}

// ODE resolves contact as a hard constraint with soft ERP 0.2 and a 1 mm
// surface layer: penetration is at most what one substep of approach leaves
// before the constraint acts (speed <= 1.5 m/s at full thrust, times dt),
// i.e. 3 cm at 20 ms, 7.5 cm at 50 ms. A hull that tunnelled would be metres below.
double PenetrationTol(double dt_s) { return 1.5 * dt_s + 0.001; }

class Contact : public ::testing::TestWithParam<std::tuple<double, Ground>> {};

TEST_P(Contact, VehiclePitchedDownAtFullThrustStopsOnTheSeabed) {
  const auto [dt, ground] = GetParam();
  const Result r = Dive(ground, dt);
  EXPECT_LT(r.worst_penetration_m, PenetrationTol(dt)) << ground.name << " dt " << dt;
  EXPECT_LT(r.final_clearance_m, 0.1) << "came to rest on the seabed, not above it";
  EXPECT_GT(r.final_clearance_m, -PenetrationTol(dt));
  std::printf("%s dt %.0f ms: worst penetration %.4f m, final clearance %.4f m\n", ground.name, dt * 1e3,
              r.worst_penetration_m, r.final_clearance_m);
  // It stays on the bottom: no vertical motion beyond sliding along the slope.
  EXPECT_LT(std::abs(r.final_descent_mps), 0.05 + std::abs(ground.slope) * 1.5);
}

INSTANTIATE_TEST_SUITE_P(Seabed, Contact,
                         ::testing::Combine(::testing::Values(0.02, 0.05),
                                            ::testing::Values(Ground{"level", 0.0}, Ground{"upslope", -0.3})),
                         [](const auto& param_info) {
                           return std::string(std::get<1>(param_info.param).name) + "_" +
                                  std::to_string(static_cast<int>(std::get<0>(param_info.param) * 1000)) + "ms";
                         });

}  // namespace
}  // namespace shoal
