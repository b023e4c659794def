// kind: poiseuille — pressure-driven channel flow between plates at y = 0 and
// y = a, compared with the analytic parabola (the study's eq. 18, Table 1,
// Fig. 4).
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "bdl/orchestrator/case.hpp"
#include "bdl/v1/bdl.pb.h"

namespace bdl::orchestrator {

class LbmLink;
class RunFolder;

// u(y) = G y (a - y) / (2 mu), G = dp / L, mu = rho nu.
struct PoiseuilleAnalytic {
  double gradient_pa_m = 0;   // G
  double viscosity_pa_s = 0;  // mu (dynamic)
  double width_m = 0;         // a
  static PoiseuilleAnalytic of(const Case& c);
  double u(double y_m) const { return gradient_pa_m * y_m * (width_m - y_m) / (2.0 * viscosity_pa_s); }
  double u_max() const { return gradient_pa_m * width_m * width_m / (8.0 * viscosity_pa_s); }
};

struct ProfileSample {
  double y_m = 0;
  double u_numeric_m_s = 0;
  double u_analytic_m_s = 0;
};

struct ProfileStats {
  double u_max_numeric = 0;         // at y = a/2, quadratic through the three nearest cells
  double u_max_analytic = 0;
  double relative_error_u_max = 0;  // |num - an| / an
  double l2_error_profile = 0;      // sqrt(sum (num - an)^2 / sum an^2)
};

// The lattice of a poiseuille case: x in [-h/2, L + h/2] (node centres at
// x = 0, h, ..., L), y in [0, a], walls at y = 0 and y = a, pressure regions
// "inlet" around x = 0 (gauge dp) and "outlet" around x = L (gauge 0).
bdl::v1::LbmConfig poiseuille_lbm_config(const Case& c);

// The column of cells nearest x (the mean of the two columns when x lies
// half-way between them), bottom to top, with the analytic velocity.
std::vector<ProfileSample> extract_profile(const bdl::v1::FieldReply& field, double x_m,
                                           const PoiseuilleAnalytic& analytic);

// The value at y of the quadratic through the three samples nearest y.
double quadratic_at(const std::vector<ProfileSample>& profile, double y_m);

ProfileStats profile_stats(const std::vector<ProfileSample>& profile, const PoiseuilleAnalytic& analytic);

struct PoiseuilleRunOptions {
  bool terminal = false;            // progress as one updating line on stderr
  double log_interval_s = 10.0;     // plain progress lines otherwise
};

// Runs the case on a connected, handshaken server. Fills `summary` as it goes
// (numerics first, so a failed run still reports them) and writes
// timeseries.csv, events.csv, profile.csv and vtk/. Throws RunError.
void run_poiseuille(const Case& c, LbmLink& lbm, const RunFolder& folder, nlohmann::ordered_json& summary,
                    const PoiseuilleRunOptions& options);

}  // namespace bdl::orchestrator
