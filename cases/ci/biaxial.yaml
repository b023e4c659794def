# A reduced biaxial test (the study's section 3.3, Table 2 material) for the
# test suite: 250 octagons of 2.14-3.56 mm instead of 2000, 50 kPa
# confinement, a short compression. A few seconds on one core.
name: ci_biaxial
kind: biaxial
seed: 42
dem:
  density: 3000            # kg/m3, Table 2
  friction: 0.6
  normal_stiffness: 2.0e8  # N/m
  shear_stiffness: 2.0e8
  local_damping: 0.1
  bond: {tensile_strength: 500, shear_strength: 500}   # N
  particles:
    shape: {polygon: 8}
    diameter: {min: 2.14e-3, max: 3.56e-3}
    count: 250
  specimen:
    width: 0.03            # m, sets the aspect (height / width = 2) of the placement
    height: 0.06
    # Negligible damping while compacting, as the study prescribes for dense
    # assemblies (its section 3.3, step 2).
    compaction: {stress: 12.5e3, friction: 0.0, target_void_ratio: 0.20, local_damping: 0.02}
biaxial:
  confining_stress: 50e3   # Pa
  strain_rate: 1.0         # 1/s (each platen at strain_rate * H / 2)
  max_axial_strain: 0.03
output:
  dir: results/ci_biaxial
  every: 500               # DEM cycles between rows
