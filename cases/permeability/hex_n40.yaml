# Permeability of a hexagonal array of discs at porosity 0.4, against
# Gebart's relation for transverse flow (Gebart 1992). 40 cells across a
# disc of 2 mm; the periodic cell (two discs) has sides rounded to whole
# cells, so the porosity simulated is reported. tau = 1: with the
# Noble-Torczynski boundary the permeability depends a little on tau (see
# docs/validation.md). Creeping flow: the pore Reynolds number is below 0.1.
name: permeability_hex_n40
kind: permeability
seed: 42
dem:
  density: 2650
  particles:
    shape: {circle: true}
    diameter: {min: 2.0e-3, max: 2.0e-3}
    count: 2
    layout: {array: hex, porosity: 0.4}
lbm:
  spacing: 5.0e-5          # m: 40 cells per diameter
  tau: 1.0
  density: 1000            # kg/m3
  viscosity: 1.0e-6        # m2/s, water
  hydraulic_radius_multiplier: 1.0
permeability:
  pressure_gradient: 1.0   # Pa/m
  axis: x
output:
  dir: results/permeability_hex_n40
