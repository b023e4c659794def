// A DemConfig with the study's Table 2 octagon assembly, shared by the DEM
// adapter's unit and integration tests.
#pragma once

#include <cstdint>

#include "bdl/v1/bdl.pb.h"

namespace bdl::test {

// Octagons of 2.14-3.56 mm, density 3000 kg/m3, k_n = k_s = 2e8 N/m,
// friction 0.6, local damping 0.1, depth 1 m, safety 0.2; bonds of
// `bond_strength_n` in tension and shear (none when 0).
inline v1::DemConfig study_dem_config(std::uint32_t count, double bond_strength_n, std::uint64_t seed) {
  v1::DemConfig c;
  c.set_depth_m(1.0);
  auto* m = c.mutable_material();
  m->set_density_kg_m3(3000);
  m->set_normal_stiffness_n_m(2e8);
  m->set_shear_stiffness_n_m(2e8);
  m->set_friction(0.6);
  m->set_local_damping(0.1);
  c.set_time_step_safety(0.2);
  if (bond_strength_n > 0) {
    c.mutable_bond()->set_tensile_strength_n(bond_strength_n);
    c.mutable_bond()->set_shear_strength_n(bond_strength_n);
  }
  auto* p = c.mutable_particles();
  p->set_polygon_sides(8);
  p->set_diameter_min_m(2.14e-3);
  p->set_diameter_max_m(3.56e-3);
  p->set_count(count);
  c.set_seed(seed);
  return c;
}

}  // namespace bdl::test
