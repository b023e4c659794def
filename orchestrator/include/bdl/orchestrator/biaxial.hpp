// kind: biaxial and kind: ucs — a rectangular DEM specimen between four
// walls (left, right, bottom, top), after the study's section 3.2 (Fig. 7, 9).
//
// Stages: preparation (placement, compaction, bonds) by dem_adapter; then
// confinement: all four walls servo at biaxial.confining_stress until the
// averaged stresses sxx and syy are within 2 % of it (ucs: all four walls
// servo at 0 until the stress has relaxed); then compression: the bottom and
// top platens move towards each other, each at v = strain_rate * H1 / 2
// (H1: the height at the start of compression), so the axial strain rate is
// 2 v / H1 = strain_rate; the side walls stay servo at the confining stress
// (ucs: at 0, i.e. they follow the specimen with no load), until
// max_axial_strain.
//
// Conventions (compression positive): axial strain = (H1 - H) / H1 with
// H = H1 - 2 v t from the platen motion; volumetric strain = (A1 - A) / A1
// with A the wall box area (DemStatus.area_m2); deviatoric stress
// q = syy - sxx from the averaged (Love-Weber) stress of dem_adapter.
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <optional>
#include <vector>

#include "bdl/orchestrator/case.hpp"
#include "bdl/v1/bdl.pb.h"

namespace bdl::orchestrator {

class DemLink;
class RunFolder;

// (h0 - h) / h0: compression positive.
double axial_strain(double h0, double h);
// (a0 - a) / a0: contraction positive, dilation negative.
double volumetric_strain(double a0, double a);

struct StressStrainRow {
  double axial_strain = 0;
  double deviatoric_stress = 0;  // Pa, syy - sxx
  double volumetric_strain = 0;
  double axial_stress = 0;       // Pa, syy
};

struct PeakInfo {
  std::size_t index = 0;
  double deviatoric_stress = 0;  // Pa
  double axial_strain = 0;
  double axial_stress = 0;       // Pa, at the peak of q
  double max_axial_stress = 0;   // Pa, the peak of syy (the ucs)
  // The curve falls after the peak by at least `drop` of it: a peak reached
  // before the end, not a curve still rising at max_axial_strain.
  bool softened = false;
};

// The largest deviatoric stress (the first one if several are equal).
// `drop`: the relative fall after the peak that counts as softening.
// Throws std::invalid_argument for an empty curve.
PeakInfo find_peak(const std::vector<StressStrainRow>& rows, double drop = 0.05);

// The brittleness of a curve: (q_peak - q_min) / q_peak, q_min the smallest
// deviatoric stress after the peak (row `peak_index`) within `window` of
// axial strain past it (to the end of the curve if that comes first). 0 when
// the peak is the last row or q_peak <= 0. Throws std::invalid_argument for
// an empty curve or a peak_index out of range.
double post_peak_drop(const std::vector<StressStrainRow>& rows, std::size_t peak_index, double window = 0.02);

// The mean deviatoric stress of the rows in the last `fraction` of the
// curve's axial strain range (first to last row), the residual strength.
// Throws std::invalid_argument for an empty curve or fraction outside (0, 1].
double residual_deviatoric_stress(const std::vector<StressStrainRow>& rows, double fraction = 0.1);

// The four walls (left, right, bottom, top) of a stage.
// Confinement: all servo at `side_stress_pa` (the platens too).
// Compression: sides servo at `side_stress_pa`, platens at `platen_velocity_m_s` towards the grains.
bdl::v1::DemLoad confinement_load(double side_stress_pa);
bdl::v1::DemLoad compression_load(double side_stress_pa, double platen_velocity_m_s);

// The DemConfig and DemPrepare of a case (rectangle from dem.specimen.width/height).
bdl::v1::DemConfig dem_config_of(const Case& c);
bdl::v1::DemPrepare dem_rectangle_prepare_of(const Case& c);

struct BiaxialRunOptions {
  bool terminal = false;
  double log_interval_s = 10.0;
  // Refuse a compression that would need more DEM cycles than this.
  std::uint64_t max_compression_cycles = 5000000;
};

// Runs a biaxial or ucs case on a connected, handshaken dem_adapter. Fills
// `summary` as it goes and writes timeseries.csv, events.csv, stress_strain.csv.
void run_biaxial(const Case& c, DemLink& dem, const RunFolder& folder, nlohmann::ordered_json& summary,
                 const BiaxialRunOptions& options);

}  // namespace bdl::orchestrator
