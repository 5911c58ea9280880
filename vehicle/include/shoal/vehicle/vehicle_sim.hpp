#pragma once
// One vehicle's rigid-body simulation: ODE (double precision) integrates the
// hull, the battery on a real slider joint (dJointCreateSlider, motor-driven,
// so moving it shifts the CG and pitches the vehicle) and the drop weight on a
// fixed joint (destroyed on release). Every hydrodynamic, hydrostatic and
// actuator force comes from the pure code in hydrodynamics.hpp and
// actuators.hpp and is applied to the hull each substep; ODE adds gravity,
// the joint constraints and seabed contact (an ODE plane tangent to the
// seabed under the vehicle, from a shoal::world::Seabed).
//
// ADDED MASS (why 20-50 ms steps are stable). Y_vdot, Z_wdot are 85 % of the
// dry mass, so applying -M_A * (last acceleration) lags one step and rings or
// diverges at large steps. Here the added-mass force is solved for, not
// lagged: each substep we form the whole assembly's rigid-body matrix M_RB
// about the reference point (hull + battery at its current position + drop
// weight), and solve
//   (M_RB + M_A) nu_dot* = tau + g_ned - C_RB(nu) nu - C_A(nu_r) nu_r - M_A [w x v_c; 0]
// for this step's acceleration (v_c: current in body axes; the last term is
// d/dt of the current seen from the turning body). We then apply
//   tau_A = -M_A (nu_dot* + [w x v_c; 0]) - C_A(nu_r) nu_r
// together with tau. ODE, integrating the true masses under tau + tau_A +
// gravity, then produces exactly M_RB nu_dot = (M_RB + M_A) nu_dot* - M_A nu_dot*,
// i.e. nu_dot = nu_dot*: the step is the same semi-implicit Euler step ODE
// would take for a body of mass M_RB + M_A (full 6x6, anisotropic, with the
// off-diagonal CG coupling), with no lag, so its stability is that of the
// damped rigid body (tested at 50 ms, tests/vehicle). Only contact forces
// (unknown before the step) are left out of the prediction; they act on the
// true mass, which is conservative for a resting contact.
//
// Determinism: single-threaded dWorldStep, auto-disable off, no
// uninitialised state: the same inputs give bit-identical states.
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <memory>

#include "shoal/vehicle/actuators.hpp"
#include "shoal/vehicle/hydrodynamics.hpp"
#include "shoal/vehicle/params.hpp"

namespace shoal::world {
class Seabed;
}

namespace shoal::vehicle {

// The water at the vehicle, evaluated by the CALLER at the vehicle's position
// at the start of the substep (the environment server's seam).
struct WaterSample {
  Eigen::Vector3d current_ned_mps{Eigen::Vector3d::Zero()};  // ocean current, NED, m/s
  double density_kgpm3{1025.0};                              // sea water density, kg/m^3
  double temperature_degc{std::numeric_limits<double>::quiet_NaN()};  // NaN = no data
  double salinity_psu{std::numeric_limits<double>::quiet_NaN()};
  double chlorophyll_ugpl{std::numeric_limits<double>::quiet_NaN()};
};

struct InitialState {
  // What v_body_mps is relative to. Through the water (the default): the
  // vehicle starts moving with the water, so the first Step adds the
  // current it is given to every body's velocity, and a uniform current
  // changes nothing but the drift (docs/MODEL.md, Invariants). Over ground:
  // a current has to drag the vehicle up to its speed first (the LRAUV
  // drift test starts that way).
  enum class Frame { kThroughWater, kOverGround };

  Eigen::Vector3d p_ned_m{Eigen::Vector3d::Zero()};       // reference point, NED, m
  Eigen::Vector3d rpy_rad{Eigen::Vector3d::Zero()};       // roll, pitch, yaw (ZYX)
  Eigen::Vector3d v_body_mps{Eigen::Vector3d::Zero()};    // body FRD, relative to velocity_frame
  Frame velocity_frame{Frame::kThroughWater};
  Eigen::Vector3d w_body_radps{Eigen::Vector3d::Zero()};  // body FRD
  double mass_position_m{0.0};                            // battery shifter, + forward
  double vbs_volume_m3{std::numeric_limits<double>::quiet_NaN()};  // NaN = model's neutral volume
  double battery_charge_ah{std::numeric_limits<double>::quiet_NaN()};  // NaN = full
  std::int64_t utime{0};                                  // sim time at start, us
};

// Ground truth at the end of the last step.
struct TruthState {
  std::int64_t utime{0};
  Eigen::Vector3d p_ned_m{Eigen::Vector3d::Zero()};
  Eigen::Vector3d rpy_rad{Eigen::Vector3d::Zero()};
  Eigen::Matrix3d r_ned_from_body{Eigen::Matrix3d::Identity()};
  Eigen::Vector3d v_body_mps{Eigen::Vector3d::Zero()};        // over ground, body FRD
  Eigen::Vector3d v_water_body_mps{Eigen::Vector3d::Zero()};  // through the water, body FRD
  Eigen::Vector3d w_body_radps{Eigen::Vector3d::Zero()};
  Eigen::Vector3d a_body_mps2{Eigen::Vector3d::Zero()};       // kinematic acceleration over ground, body FRD
  Eigen::Vector3d current_ned_mps{Eigen::Vector3d::Zero()};   // current used in the last step
  double mass_position_m{0.0};                                // slider joint position
  std::int64_t seabed_contact_substeps{0};  // substeps so far in which the hull touched the seabed
  double depth_m() const { return p_ned_m.z(); }
  double speed_mps() const { return v_body_mps.norm(); }
};

class VehicleSim {
 public:
  // Throws ModelError if params fail ValidateVehicleParams.
  VehicleSim(const VehicleParams& params, const InitialState& initial);
  ~VehicleSim();
  VehicleSim(const VehicleSim&) = delete;
  VehicleSim& operator=(const VehicleSim&) = delete;
  VehicleSim(VehicleSim&&) noexcept;
  VehicleSim& operator=(VehicleSim&&) noexcept;

  // Advances dt_s (> 0, typically 0.02) with `cmd` held and `water` sampled
  // at the start of the step.
  void Step(const ActuatorCommand& cmd, const WaterSample& water, double dt_s);
  // Before the first Step, for a start through the water: moves every body
  // with `current_ned_mps` now, so that the state at the start (truth(), the
  // t = 0 sensors) is over ground as well; the first Step then does not add
  // it again. Given the current that the first Step gets, the run is
  // bit-identical to one without this call. Does nothing after the first
  // Step, or for a start over ground.
  void StartInWater(const Eigen::Vector3d& current_ned_mps);

  // The reference point's position (NED), bit-equal to truth().p_ned_m at a
  // fraction of its cost (the node asks for it twice per substep).
  Eigen::Vector3d position_ned_m() const;
  TruthState truth() const;
  const ActuatorState& actuators() const;
  const BatteryState& battery() const;
  const VehicleParams& params() const;
  std::int64_t utime() const;

  // Seabed for contact (and nothing else); nullptr = no seabed. Not owned;
  // must outlive the sim or be reset.
  void SetSeabed(const world::Seabed* seabed);
  // Fault hook: thrust (and torque) scale, 1 = clean, 0.3 = heavily fouled.
  void SetThrustFactor(double factor);
  double thrust_factor() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace shoal::vehicle
