# The small Poiseuille case the test suite runs: h = 5 mm, BGK, tau = 0.8.
# Source: the study's Table 1 (a, L, rho, nu, dp) and Fig. 4 (its coarsest lattice).
name: ci_poiseuille
kind: poiseuille
lbm:
  spacing: 5.0e-3        # m, lattice spacing h
  tau: 0.8
  density: 803           # kg/m3
  viscosity: 3.0e-5      # m2/s
  collision: bgk
poiseuille:
  width: 0.1             # m, a
  length: 0.1            # m, L
  pressure_difference: 5.78e-3   # Pa
output:
  dir: results/ci_poiseuille
