# The study's sedimentation benchmark (cases/sedimentation/disc.yaml) on a
# coarser lattice for the test suite: h = 0.2 mm (12.5 cells across the disc)
# and tau = 0.6, so that the run takes a few seconds. The validation test
# (tests/validation/sedimentation_test.cpp) states what this resolution can
# be held to.
name: ci_sedimentation
kind: sedimentation
seed: 42
dem:
  density: 1250            # kg/m3, rho_p
  local_damping: 0.0       # free motion
  particles:
    shape: {circle: true}
    diameter: {min: 2.5e-3, max: 2.5e-3}
    count: 1
lbm:
  spacing: 2.0e-4          # m
  tau: 0.6
  density: 1000            # kg/m3, rho_f
  viscosity: 1.0e-5        # m2/s
  hydraulic_radius_multiplier: 1.0
sedimentation:
  container: [0.02, 0.06]  # m
  start: [0.01, 0.04]      # m
  gravity: [0, -9.81]      # m/s2
  duration: 0.6            # s
output:
  dir: results/ci_sedimentation
  every: 1000              # DEM cycles between trajectory rows
