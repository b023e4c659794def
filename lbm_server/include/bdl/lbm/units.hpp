// Conversions between SI and lattice units for the D2Q9 solver.
//
// Lattice units: length in h, time in dt_lb, density in rho_0. Then
//   dt_lb = (tau - 1/2) h^2 / (3 nu)           [s]
//   c     = h / dt_lb                          [m/s], lattice speed
//   c_s   = c / sqrt(3)                        [m/s], speed of sound
//   p     = c_s^2 rho                          [Pa]
#pragma once

#include <cmath>

namespace bdl::lbm {

struct Units {
  double h_m;        // [m]      lattice spacing
  double dt_s;       // [s]      time step
  double rho0;       // [kg/m3]  reference density
  double nu_m2_s;    // [m2/s]   kinematic viscosity
  double tau;        // [1]      relaxation time
  double depth_m;    // [m]      out-of-plane thickness

  static Units from(double h_m, double tau, double nu_m2_s, double rho0_kg_m3, double depth_m) {
    return Units{h_m, (tau - 0.5) * h_m * h_m / (3.0 * nu_m2_s), rho0_kg_m3, nu_m2_s, tau, depth_m};
  }

  double c() const { return h_m / dt_s; }                  // [m/s]
  double cs() const { return c() / std::sqrt(3.0); }       // [m/s]

  double velocity_to_lattice(double v_m_s) const { return v_m_s / c(); }        // m/s -> [1]
  double velocity_to_si(double v_lu) const { return v_lu * c(); }               // [1] -> m/s
  double density_to_lattice(double rho_kg_m3) const { return rho_kg_m3 / rho0; }  // kg/m3 -> [1]
  double density_to_si(double rho_lu) const { return rho_lu * rho0; }           // [1] -> kg/m3
  // Gauge pressure p - c_s^2 rho0 [Pa] <-> lattice density [1].
  double gauge_pressure_to_density_lattice(double p_pa) const { return 1.0 + p_pa / (cs() * cs() * rho0); }
  double density_lattice_to_gauge_pressure(double rho_lu) const { return (rho_lu - 1.0) * cs() * cs() * rho0; }
  // Force per unit volume [N/m3] -> lattice force density [1] (per node per step).
  double force_density_to_lattice(double f_n_m3) const { return f_n_m3 * dt_s * dt_s / (rho0 * h_m); }
  // Lattice momentum change of one node per step [1] -> force on the whole depth [N].
  double node_force_to_si(double f_lu) const { return f_lu * node_mass_to_si(1.0) * c() / dt_s; }
  // Lattice torque (node force [1] times lever [h]) -> N m on the whole depth.
  double node_torque_to_si(double t_lu) const { return node_force_to_si(t_lu) * h_m; }
  // Lattice mass of one node [1] -> kg on the whole depth.
  double node_mass_to_si(double m_lu) const { return m_lu * rho0 * h_m * h_m * depth_m; }
  // Lattice momentum of one node [1] -> kg m/s on the whole depth.
  double node_momentum_to_si(double p_lu) const { return node_mass_to_si(p_lu) * c(); }
  double time_to_si(double steps) const { return steps * dt_s; }
};

}  // namespace bdl::lbm
