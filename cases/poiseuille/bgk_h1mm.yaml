# Pressure-driven Poiseuille channel flow, h = 1 mm, BGK collision.
# Source: the study's Table 1 (a, L, rho, nu, dp) and its Fig. 4 (h = 5, 2, 1 mm); tau = 0.8.
name: poiseuille_bgk_h1mm
kind: poiseuille
lbm:
  spacing: 1.0e-3        # m, lattice spacing h
  tau: 0.8
  density: 803           # kg/m3
  viscosity: 3.0e-5      # m2/s
  collision: bgk
poiseuille:
  width: 0.1             # m, a
  length: 0.1            # m, L
  pressure_difference: 5.78e-3   # Pa
