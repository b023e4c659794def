# Permeability of the study's 2000-octagon assembly (Table 2 material,
# compacted at 12.5 kPa) with the study's fluid and lattice (h = 0.2 mm,
# tau = 0.521, rho_f = 803 kg/m3, nu = 3e-5 m2/s), held still, at hydraulic
# radius multiplier 0.9. Compare with specimen_rh70/rh90 and
# with Kozeny-Carman at the specimen's porosity: in 2D a packing of touching
# grains has no connected pore space at multiplier 1, which is why the
# hydraulic shape is shrunk. Flow along x between walls at y_min and y_max.
name: permeability_specimen_rh90
kind: permeability
seed: 42
dem:
  density: 3000            # kg/m3, Table 2
  friction: 0.6
  normal_stiffness: 2.0e8  # N/m
  shear_stiffness: 2.0e8
  local_damping: 0.1
  particles:
    shape: {polygon: 8}
    diameter: {min: 2.14e-3, max: 3.56e-3}
    count: 2000
  specimen:
    width: 0.12            # m, a square placement region
    height: 0.12
    compaction: {stress: 12.5e3, friction: 0.0, target_void_ratio: 0.20}
lbm:
  spacing: 2.0e-4          # m
  tau: 0.521
  density: 803             # kg/m3
  viscosity: 3.0e-5        # m2/s
  hydraulic_radius_multiplier: 0.9
permeability:
  pressure_gradient: 1000  # Pa/m
  axis: x
output:
  dir: results/permeability_specimen_rh90
