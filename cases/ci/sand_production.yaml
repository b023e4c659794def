# A reduced sand production (TWHC) test for the suite: 400 of the study's
# octagons (2.14-3.56 mm) in a ring of about 28 mm with an 8 mm cavity, a
# lattice of the study (0.2 mm), three stress levels of 20,000 cycles
# each (the study: nine of 2,000,000) and half the study's pressure ramp in three
# steps. Bonds of B1 strength (50 N); the trend tests override dem.bond,
# dem.specimen.cavity_diameter, the schedule and the seed (each trend is a
# sum over the specimens of seeds 1, 2 and 3).
name: ci_sand_production
kind: sand_production
seed: 42
dem:
  density: 3000            # kg/m3, Table 2
  friction: 0.6
  normal_stiffness: 2.0e8  # N/m
  shear_stiffness: 2.0e8
  local_damping: 0.1
  bond: {tensile_strength: 50, shear_strength: 50}   # N, B1
  particles:
    shape: {polygon: 8}
    diameter: {min: 2.14e-3, max: 3.56e-3}
    count: 400
  specimen:
    outer_radius: 0.028
    cavity_diameter: 0.008
    compaction: {stress: 12.5e3, friction: 0.0, target_void_ratio: 0.20}
lbm:
  spacing: 2.0e-4          # m, the study's
  # The study's 0.521 gives a lattice speed of sound of 12.4 m/s, and grains
  # leaving these small rings (with the fluid they drag) pass Mach 0.1
  # (0.09-0.22 measured). 0.5105 (24.7 m/s) gave 0.04-0.09 on the suite's
  # rings but up to 0.119 on the same rings prepared again with the grains
  # numbered by space (rings that turn catastrophic); 0.5075 (34.6 m/s) keeps
  # a margin. The lattice time step is 0.36 times the study's, and TRT keeps
  # it accurate this near 1/2. Same fluid, same lattice spacing.
  tau: 0.5075
  collision: trt
  density: 803             # kg/m3, Table 4
  viscosity: 3.0e-5        # m2/s
  hydraulic_radius_multiplier: 0.8
schedule:
  confining_stress: [50e3, 200e3, 400e3]   # Pa
  cycles_per_stage: 20000
  pressure_ramp: [0, 1.5e3, 3.0e3]         # Pa, outer minus inner: half the study's, the ring is half as thick
  stop_at_catastrophic: true
output:
  dir: results/ci_sand_production
  every: 2000
  snapshot_every: 0
