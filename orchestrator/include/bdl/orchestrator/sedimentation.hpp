// kind: sedimentation — one grain falling from rest in a closed container of
// fluid under gravity (the study's Fig. 6; Glowinski et al. 2001, Wan & Turek
// 2006): the coupled benchmark of the DEM–LBM exchange.
//
// The lbm_server holds the container (half-way bounce-back on its four
// sides); dem_adapter holds the grain and the container's walls, with gravity
// reduced by buoyancy (1 - rho_f / rho_p), and exchanges with the server once
// per LBM step (n_sub DEM steps each). Rows of trajectory.csv
// (time,x,y,vx,vy,omega) are taken every max(1, output.every / n_sub)
// exchanges.
//
// Results (summary.json): terminal_velocity = the largest settling speed
// |vy| reached (the disc decelerates only near the bottom), time_to_terminal
// = the first time |vy| reaches 99 % of it, reynolds_terminal =
// rho_p U d / (rho_f nu) (the benchmark's definition, on the particle
// density).
#pragma once

#include <nlohmann/json.hpp>

#include <vector>

#include "bdl/orchestrator/case.hpp"
#include "bdl/orchestrator/coupling.hpp"
#include "bdl/v1/bdl.pb.h"

namespace bdl::orchestrator {

class DemLink;
class LbmLink;
class RunFolder;

struct TrajectorySample {
  double time = 0;  // s
  double x = 0, y = 0, vx = 0, vy = 0, omega = 0;
};

struct SettlingResult {
  double terminal_velocity = 0;  // m/s, magnitude
  double time_to_terminal = 0;   // s
  std::size_t index = 0;         // sample of the largest speed
};

// Throws std::invalid_argument for an empty trajectory.
SettlingResult settling_of(const std::vector<TrajectorySample>& samples);

// A drag-balance estimate of the settling speed for the Mach check: weight
// less buoyancy of a cylinder per depth against a drag coefficient of 2.
double expected_settling_speed(const Case& c);

// The lbm_server configuration of the container.
bdl::v1::LbmConfig sedimentation_lbm_config(const Case& c);

// Runs the case on a connected lbm_server and dem_adapter; fills `summary`
// and writes trajectory.csv and timeseries.csv as it goes.
void run_sedimentation(const Case& c, LbmLink& lbm, DemLink& dem, const RunFolder& folder,
                       nlohmann::ordered_json& summary, const CoupledRunOptions& options);

}  // namespace bdl::orchestrator
