// kind: sand_production — the thick-walled hollow cylinder (TWHC) test of
// the study, coupled: a bonded (or unbonded) ring of grains with a drilled
// cavity, loaded on its outer boundary, with fluid driven inwards from an
// outer pressure frame to the cavity.
//
// Sequence (DESIGN.md sections 4 and 7): dem_adapter prepares the ring
// (placement, compaction, bonds, drilling); the lattice is set around the
// reached radius R: the outer pressure region is the frame outside the square
// of half-width R + 2 mm, the inner one the square of half-width
// 0.9 r_c / sqrt(2) in the cavity, the lattice reaching 3 mm beyond the
// frame's inner edge. For each confining stress of the schedule,
// cycles_per_stage DEM cycles with the outer pressure stepping through
// pressure_ramp in equal shares (inner at 0), each change (the stress's too)
// reached in ten increments over the first schedule.ramp_cycles of its
// segment (stage; omitted, one output interval; for the pressure at most half
// the segment), the row's
// pressure_difference the one applied (LoadRamp); every output.every cycles the
// grains whose centres lie in the cavity are produced (removed from both
// solvers, one events.csv row each), the bond breaks are logged, and a
// timeseries.csv row is written.
//
// Stage results: produced grains, mean stress, relaxation (applied - mean) /
// applied, r_tensile, r_shear and the sanding type from the constant-pressure
// segments: "none" (nothing produced), "transient" (in one segment only),
// "semi-continuous" (in some but not all), "continuous" (in every segment).
// Initiation: the first stage with a produced grain. Catastrophic: the first
// stage whose cumulative production exceeds produced_fraction of the grains
// present after drilling, or whose relaxation exceeds stress_relaxation.
//
// Checkpoints: after every completed constant-pressure segment that the run
// goes on from, the folder's checkpoint/ holds both solvers' states
// (dem.state, lbm.state, written by the servers themselves) and run.json
// (this loop's counters, the stage in progress, the summary so far, the sizes
// of timeseries.csv and events.csv). It is built in checkpoint.new/ and
// swapped in whole. With options.resume the run reads it back instead of
// preparing a specimen, cuts the CSV files back to their sizes at the
// checkpoint and goes on with the next segment: the rows, events
// and stages come out as the run that was never stopped would have written
// them, to the digit.
#pragma once

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "bdl/orchestrator/case.hpp"
#include "bdl/orchestrator/coupling.hpp"
#include "bdl/v1/bdl.pb.h"

namespace bdl::orchestrator {

class DemLink;
class LbmLink;
class RunFolder;

// A load changed from `from` to `to` over `cycles` DEM cycles in about ten
// increments (the confining stress at a stage's start, the outer pressure at
// a segment's): a step would shake the ring and send a sound wave through the
// lattice that the study's quasi-static loading does not mean. The run asks
// for at most max_chunk() cycles, then applies advance(cycles run): the value
// at the chunk's end, `to` once the ramp is over. Pa.
class LoadRamp {
 public:
  LoadRamp(double from, double to, std::uint64_t cycles) : from_(from), to_(to), total_(cycles), left_(cycles) {}
  // The ramp as a checkpoint left it, `left` of its `cycles` still to run.
  static LoadRamp resumed(double from, double to, std::uint64_t cycles, std::uint64_t left) {
    LoadRamp r(from, to, cycles);
    r.left_ = std::min(left, cycles);
    return r;
  }
  bool active() const { return left_ > 0; }
  std::uint64_t left() const { return left_; }
  // The longest chunk that keeps to the increments (no limit once over).
  std::uint64_t max_chunk() const;
  double advance(std::uint64_t chunk);

 private:
  double from_, to_;
  std::uint64_t total_, left_;
};

// "none", "transient", "semi-continuous" or "continuous" from the grains
// produced in each constant-pressure segment of a stage.
std::string sanding_type(const std::vector<std::uint64_t>& produced_per_segment);

// The lattice of a ring of radius `radius_m` with a cavity of `cavity_radius_m`.
bdl::v1::LbmConfig ring_lbm_config(const Case& c, double radius_m, double cavity_radius_m);

void run_sand_production(const Case& c, LbmLink& lbm, DemLink& dem, const RunFolder& folder,
                         nlohmann::ordered_json& summary, const CoupledRunOptions& options);

// The case as a checkpoint records and compares it (run.json's "case"): the
// thread counts do not change a result, so a resumed run may use others, and
// the folder may have moved.
std::string case_fingerprint(Case c);

// The folder's checkpoint (checkpoint/, or checkpoint.old/ when a swap was
// cut short), or none.
std::optional<std::string> checkpoint_dir(const RunFolder& folder);

}  // namespace bdl::orchestrator
