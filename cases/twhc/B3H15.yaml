# The study's sand production test B3H15 (Table 3): a ring of 2000
# octagons (2.14-3.56 mm, Table 2 material), outer radius about 60 mm, a
# 15 mm cavity; the fluid and lattice of Table 4 (h = 0.2 mm, tau = 0.521,
# rho_f = 803 kg/m3, nu = 3e-5 m2/s, hydraulic radius multiplier 0.8);
# confining stress raised from 50 to 800 kPa, 2,000,000 DEM cycles per level,
# the pressure difference raised from 0 to 6 kPa in four steps within each.
name: B3H15
kind: sand_production
seed: 42
dem:
  density: 3000            # kg/m3
  friction: 0.6
  normal_stiffness: 2.0e8  # N/m
  shear_stiffness: 2.0e8
  local_damping: 0.1
  bond: {tensile_strength: 5000, shear_strength: 5000}   # N (Table 3: UCS 87.79 kPa)
  particles:
    shape: {polygon: 8}
    diameter: {min: 2.14e-3, max: 3.56e-3}
    count: 2000
  specimen:
    outer_radius: 0.060
    cavity_diameter: 0.015
    # No local damping while compacting: DESIGN.md's local damping acts on each
    # Cartesian component, and at the material's 0.1 it pressed this ring into a
    # rounded square (outer reach 61-74 mm, diagonals over axes 1.15). The study
    # compacts dense assemblies with negligible damping (section 3.3, step 2);
    # the friction of 0.1 is what dissipates instead (frictionless and undamped,
    # the grains had not settled after 300 s). Reached: 0.1955, reach 65.8-69.9 mm, 1.016.
    compaction: {stress: 12.5e3, friction: 0.1, local_damping: 0, target_void_ratio: 0.20}
lbm:
  spacing: 2.0e-4          # m
  tau: 0.521
  density: 803             # kg/m3
  viscosity: 3.0e-5        # m2/s
  hydraulic_radius_multiplier: 0.8
schedule:
  confining_stress: [50e3, 100e3, 200e3, 300e3, 400e3, 500e3, 600e3, 700e3, 800e3]   # Pa
  cycles_per_stage: 2000000
  pressure_ramp: [0, 1.5e3, 3.0e3, 4.5e3, 6.0e3]   # Pa, outer minus inner
  stop_at_catastrophic: true
criteria:
  catastrophic: {produced_fraction: 0.10, stress_relaxation: 0.5}
output:
  dir: results/B3H15
  every: 10000             # DEM cycles between time-series rows
  snapshot_every: 200000   # DEM cycles between VTK snapshots
