#pragma once
// Pure hydrodynamics and hydrostatics of a rigid AUV hull (Eigen only).
//
// Model (Fossen 2011, eq. 6.1-6.3 and 7.190 with the relative-velocity form):
//   (M_RB + M_A) nu_dot + C_RB(nu) nu + C_A(nu_r) nu_r + D(nu_r) nu_r + g(eta) = tau
// with nu = [u v w p q r] (body FRD, over ground, at the reference point) and
// nu_r = nu - [R^T v_c; 0] the velocity through the water (v_c: ocean current,
// NED). All wrenches here are [force N; moment N m] in the body frame about the
// reference point, and are the force ON the vehicle (so damping comes out
// negative along the motion).
//  - M_A = -diag(X_udot, Y_vdot, Z_wdot, K_pdot, M_qdot, N_rdot) (Fossen 6.53).
//  - D(nu_r) nu_r = -diag(X_u..N_r) nu_r - diag(X_uu|u|..N_rr|r|) nu_r (6.66).
//  - C_A(nu_r) nu_r for a diagonal M_A (Fossen 6.43): with a = M_A11 v_r and
//    b = M_A22 w, C_A nu_r = [w x a; v_r x a + w x b] (Kirchhoff); passive:
//    nu_r^T C_A nu_r = 0, it carries the Munk moment.
//  - C_RB(nu) nu about an origin at r_g from the CG (Newton-Euler, 3.57):
//    [m (w x v + w x (w x r_g)); w x I_o w + m r_g x (w x v)].
//  - Buoyancy B = rho g V f(d) acts up (-z NED) at the CB, f = smoothstep of
//    the CB depth d across the hull's diameter: 1 submerged, 0 in air, C1 in
//    between so a positively buoyant hull settles on the surface.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "shoal/vehicle/params.hpp"

namespace shoal::vehicle {

inline constexpr double kPi = 3.14159265358979323846;

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

inline Eigen::Matrix3d Skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d s;
  s << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return s;
}

// A wrench from a force applied at a point (body frame, about the origin).
inline Vector6d WrenchAt(const Eigen::Vector3d& f_body_n, const Eigen::Vector3d& r_body_m) {
  Vector6d w;
  w << f_body_n, r_body_m.cross(f_body_n);
  return w;
}

// Positive-definite added-mass matrix M_A (kg, kg m^2).
inline Matrix6d AddedMassMatrix(const HydrodynamicParams& h) {
  Vector6d d;
  d << -h.x_udot_kg, -h.y_vdot_kg, -h.z_wdot_kg, -h.k_pdot_kgm2, -h.m_qdot_kgm2, -h.n_rdot_kgm2;
  return d.asDiagonal();
}

// -D(nu_r) nu_r: the damping wrench on the hull.
inline Vector6d DampingWrench(const HydrodynamicParams& h, const Vector6d& nu_r) {
  Vector6d lin, quad;
  lin << h.x_u_kgps, h.y_v_kgps, h.z_w_kgps, h.k_p_kgm2ps, h.m_q_kgm2ps, h.n_r_kgm2ps;
  quad << h.x_uu_kgpm, h.y_vv_kgpm, h.z_ww_kgpm, h.k_pp_kgm2, h.m_qq_kgm2, h.n_rr_kgm2;
  return (lin.array() * nu_r.array() + quad.array() * nu_r.array().abs() * nu_r.array()).matrix();
}

// C_A(nu_r) nu_r for a diagonal M_A (the wrench on the hull is its negative).
inline Vector6d AddedMassCoriolis(const Matrix6d& m_a, const Vector6d& nu_r) {
  const Eigen::Vector3d v = nu_r.head<3>();
  const Eigen::Vector3d w = nu_r.tail<3>();
  const Eigen::Vector3d a = m_a.topLeftCorner<3, 3>() * v + m_a.topRightCorner<3, 3>() * w;
  const Eigen::Vector3d b = m_a.bottomLeftCorner<3, 3>() * v + m_a.bottomRightCorner<3, 3>() * w;
  Vector6d c;
  c << w.cross(a), v.cross(a) + w.cross(b);
  return c;
}

// Rigid-body mass matrix about an origin with the CG at r_g (Fossen 3.44).
inline Matrix6d RigidBodyMassMatrix(double m_kg, const Eigen::Vector3d& r_g_m, const Eigen::Matrix3d& i_o_kgm2) {
  Matrix6d m;
  m << m_kg * Eigen::Matrix3d::Identity(), -m_kg * Skew(r_g_m), m_kg * Skew(r_g_m), i_o_kgm2;
  return m;
}

// C_RB(nu) nu about an origin with the CG at r_g.
inline Vector6d RigidBodyCoriolis(double m_kg, const Eigen::Vector3d& r_g_m, const Eigen::Matrix3d& i_o_kgm2,
                                  const Vector6d& nu) {
  const Eigen::Vector3d v = nu.head<3>();
  const Eigen::Vector3d w = nu.tail<3>();
  Vector6d c;
  c << m_kg * (w.cross(v) + w.cross(w.cross(r_g_m))), w.cross(i_o_kgm2 * w) + m_kg * r_g_m.cross(w.cross(v));
  return c;
}

// Submerged fraction in [0, 1] of a hull of diameter `hull_diameter_m` whose
// CB is at `cb_depth_m` (+ down): C1 smoothstep from -D/2 (in air) to +D/2.
inline double SubmergedFraction(double cb_depth_m, double hull_diameter_m) {
  const double x = std::clamp(cb_depth_m / hull_diameter_m + 0.5, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

// Buoyancy of `volume_m3` at `r_body_m`, scaled by `submerged_fraction`, as a
// body wrench. `r_body_from_ned` rotates NED vectors into the body frame (R^T).
inline Vector6d BuoyancyWrench(double volume_m3, const Eigen::Vector3d& r_body_m, double density_kgpm3,
                               double gravity_mps2, double submerged_fraction,
                               const Eigen::Matrix3d& r_body_from_ned) {
  const Eigen::Vector3d f_ned(0.0, 0.0, -density_kgpm3 * gravity_mps2 * volume_m3 * submerged_fraction);
  return WrenchAt(r_body_from_ned * f_ned, r_body_m);
}

// Roll-pitch-yaw (ZYX) from a body-to-NED rotation.
inline Eigen::Vector3d RpyFromRotation(const Eigen::Matrix3d& r) {
  const double pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  return {std::atan2(r(2, 1), r(2, 2)), pitch, std::atan2(r(1, 0), r(0, 0))};
}

inline Eigen::Matrix3d RotationFromRpy(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

}  // namespace shoal::vehicle
