// kind: permeability — steady flow through fixed grains driven by a body
// force equal to permeability.pressure_gradient G, and Darcy's law
// K = mu q / G, q the superficial velocity (the mean of the flow-direction
// velocity over every cell, solid ones included).
//
// Two media:
//  * dem.particles.layout: a regular hex or square array of discs of
//    dem.particles.diameter in a box periodic both ways. The hex cell is
//    a x a sqrt(3) with two discs, the square cell a x a with one, each side
//    rounded to whole cells, so the porosity simulated (reported) differs a
//    little from the one asked for. Compared with Gebart (1992).
//  * otherwise a rectangle specimen prepared as for biaxial (dem.specimen),
//    held still: the lattice covers the grains' extent, walls on the two
//    sides parallel to the flow, periodic along it. Compared with
//    Kozeny–Carman at the specimen's porosity (void ratio e: n = e / (1 + e)).
//
// The run stops when q changes by less than 1e-5 of itself over a check
// interval (`every` LBM steps), or at max_steps.
#pragma once

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdint>
#include <vector>

#include "bdl/orchestrator/case.hpp"
#include "bdl/orchestrator/coupling.hpp"

namespace bdl::orchestrator {

class DemLink;
class LbmLink;
class RunFolder;

// Gebart (1992), transverse flow through a regular array of fibres (discs)
// of radius r at solid fraction vf: k = C1 (sqrt(vf_max / vf) - 1)^(5/2) r^2.
double gebart_permeability(LayoutArray array, double solid_fraction, double radius_m);
// Kozeny–Carman: k = n^3 d^2 / (16 K (1 - n)^2), K = 5 (DESIGN.md section 6).
double kozeny_carman_permeability(double porosity, double diameter_m);

struct ArrayLayout {
  double width = 0, height = 0;         // m, the periodic box
  std::vector<double> x, y;             // m, disc centres
  double radius = 0;                    // m
  double porosity = 0;                  // of the box as rounded to whole cells
};
// The periodic cell of a regular array at (about) `porosity`, sides rounded
// to whole cells of `spacing_m`. Throws std::invalid_argument when the discs
// would touch (porosity below the array's closest packing).
ArrayLayout array_layout(LayoutArray array, double porosity, double diameter_m, double spacing_m);

struct PermeabilityRunOptions : CoupledRunOptions {
  std::uint64_t check_every = 500;     // LBM steps between checks of q
  double tolerance = 1e-5;             // relative change of q per check
  std::uint64_t max_steps = 200000;
};

void run_permeability(const Case& c, LbmLink& lbm, DemLink& dem, const RunFolder& folder,
                      nlohmann::ordered_json& summary, const PermeabilityRunOptions& options);

}  // namespace bdl::orchestrator
