# Single disc settling in a closed box (the study's Fig. 6; Glowinski et al.
# 2001, Wan & Turek 2006, Wu & Shu 2010): container 2 cm x 6 cm with no-slip
# walls, a disc of 2.5 mm starting at (1 cm, 4 cm) from rest. Published
# terminal velocity 5.5-5.6 cm/s (Re_max = rho_p U d / mu = 17.15-17.45).
# h = 0.1 mm gives 25 cells across the disc; tau = 0.65 as in the study.
name: sedimentation_disc
kind: sedimentation
seed: 42
dem:
  density: 1250            # kg/m3, rho_p
  local_damping: 0.0       # free motion: Cundall damping would slow the fall
  particles:
    shape: {circle: true}
    diameter: {min: 2.5e-3, max: 2.5e-3}
    count: 1
lbm:
  spacing: 1.0e-4          # m
  tau: 0.65
  density: 1000            # kg/m3, rho_f
  viscosity: 1.0e-5        # m2/s
  hydraulic_radius_multiplier: 1.0   # the disc as it is
sedimentation:
  container: [0.02, 0.06]  # m
  start: [0.01, 0.04]      # m
  gravity: [0, -9.81]      # m/s2
  duration: 0.8            # s: past the terminal velocity (from about 0.4 s) and before the bottom
output:
  dir: results/sedimentation_disc
  every: 1000              # DEM cycles between trajectory rows
