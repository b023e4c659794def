# The reduced sand production test without bonds and with discs, so that it
# runs on both DEM backends from this one file:
#   orchestrator run cases/ci/sand_production_unbonded.yaml
#   orchestrator run cases/ci/sand_production_unbonded.yaml --set dem.backend=liggghts \
#       --set dem.liggghts.script=cases/liggghts/monolayer_2d.in
# Otherwise as cases/ci/sand_production.yaml: 400 grains of 2.14-3.56 mm in a
# ring of about 28 mm, an 8 mm cavity, the study's lattice and fluid.
name: ci_sand_production_unbonded
kind: sand_production
seed: 42
dem:
  density: 3000            # kg/m3, Table 2
  friction: 0.6
  normal_stiffness: 2.0e8  # N/m
  shear_stiffness: 2.0e8
  local_damping: 0.1
  particles:
    shape: {circle: true}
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
  dir: results/ci_sand_production_unbonded
  every: 2000
  snapshot_every: 0
