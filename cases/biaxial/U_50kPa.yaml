# The study's biaxial test (section 3.3, Fig. 7 and 9): 2000 octagons of
# 2.14-3.56 mm, Table 2 material, compaction at 12.5 kPa to a planar void
# ratio of 0.20, unbonded, 50 kPa confinement, then vertical compression.
# The study gives no specimen size, strain rate or final strain: the
# rectangle has the aspect 2 and the area 2000 grains fill at e = 0.2; the
# strain rate keeps the inertial number near 3e-4 (quasi-static).
name: biaxial_U_50kPa
kind: biaxial
seed: 42
dem:
  density: 3000            # kg/m3, Table 2
  friction: 0.6
  normal_stiffness: 2.0e8  # N/m
  shear_stiffness: 2.0e8
  local_damping: 0.1
  # bond omitted: unbonded (the study's reference model)
  particles:
    shape: {polygon: 8}
    diameter: {min: 2.14e-3, max: 3.56e-3}
    count: 2000
  specimen:
    width: 0.084           # m (sets the aspect of the placement; the reached size is reported)
    height: 0.168
    # Negligible damping while compacting, as the study prescribes for dense
    # assemblies (its section 3.3, step 2): at the material's 0.1 the
    # frictionless rectangle jams at 0.237, at 0.02 it settles at 0.195.
    compaction: {stress: 12.5e3, friction: 0.0, target_void_ratio: 0.20, local_damping: 0.02}
biaxial:
  confining_stress: 50e3  # Pa
  strain_rate: 0.5         # 1/s
  max_axial_strain: 0.10
output:
  dir: results/biaxial_U_50kPa
  every: 1000              # DEM cycles between rows
