// Poiseuille channel through the whole system: orchestrator -> lbm_server.
//
// References:
//  * The study's Table 1 and Fig. 4 (a = L = 0.1 m, rho = 803 kg/m3,
//    nu = 3e-5 m2/s, dp = 5.78e-3 Pa, BGK, tau = 0.8): its centreline errors
//    9.61 %, 3.77 %, 0.23 % at h = 5, 2, 1 mm are the ceilings here.
//  * The analytic lattice solution for BGK with half-way bounce-back (He et
//    al. 1997): parabola plus the offset G h^2 (16 L - 3) / (24 mu),
//    L = (tau - 1/2)^2, so the centreline error is (h / a)^2 (16 L - 3) / 3;
//    TRT with Lambda = 3/16 has none.
// Tolerances: the body-force runs stop at a change of 1e-11 per step, which
// leaves a residual below 1e-6 of u_max at h = 2 mm (about 1e-11 times the
// viscous time a^2 / (pi^2 nu) in steps); the offset is checked to 3 % of
// itself, the TRT error to 1e-5.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "bdl/test/run_case.hpp"

namespace {

namespace fs = std::filesystem;

nlohmann::json run_case(const std::string& name, const std::string& extra = "") {
  return bdl::test::run_orchestrator_case(BDL_ORCHESTRATOR_EXE, BDL_SOURCE_DIR, "cases/poiseuille/" + name + ".yaml",
                                          name, extra);
}

TEST(Poiseuille, PressureDrivenBgkBeatsTheStudyAndConvergesAtSecondOrder) {
  const double h[] = {5e-3, 2e-3, 1e-3};
  const double ceiling[] = {0.0961, 0.0377, 0.0023};
  const char* names[] = {"bgk_h5mm", "bgk_h2mm", "bgk_h1mm"};
  double err[3];
  for (int k = 0; k < 3; ++k) {
    const auto s = run_case(names[k]);
    err[k] = s.at("relative_error_u_max").get<double>();
    EXPECT_LT(err[k], ceiling[k]) << names[k];
    std::printf("pressure-driven BGK h = %g mm: centreline error %.4f %% (study %.2f %%)\n", h[k] * 1e3,
                100 * err[k], 100 * ceiling[k]);
  }
  for (int k = 0; k < 2; ++k) {
    const double order = std::log(err[k] / err[k + 1]) / std::log(h[k] / h[k + 1]);
    std::printf("observed order between h = %g and %g mm: %.2f\n", h[k] * 1e3, h[k + 1] * 1e3, order);
    EXPECT_GT(order, 1.8);
    EXPECT_LT(order, 2.3);
  }
}

TEST(Poiseuille, BodyForceBgkShowsItsBounceBackOffsetAndTrtRemovesIt) {
  const double a = 0.1, tau = 0.8, L = (tau - 0.5) * (tau - 0.5);
  for (const auto& [name, h] : {std::pair{"bgk_h5mm", 5e-3}, std::pair{"bgk_h2mm", 2e-3}}) {
    const auto s = run_case(name, "--set poiseuille.drive=body_force --set poiseuille.tolerance=1e-11");
    const double signed_err = s.at("u_max_numeric").get<double>() / s.at("u_max_analytic").get<double>() - 1;
    const double offset = (h / a) * (h / a) * (16 * L - 3) / 3;
    std::printf("body-force BGK h = %g mm: error %.3e, analytic offset %.3e\n", h * 1e3, signed_err, offset);
    EXPECT_NEAR(signed_err, offset, 0.03 * std::abs(offset)) << name;
  }
  for (const char* name : {"trt_h5mm", "trt_h2mm"}) {
    const auto s = run_case(name, "--set poiseuille.drive=body_force --set poiseuille.tolerance=1e-11");
    const double e = s.at("relative_error_u_max").get<double>();
    std::printf("body-force TRT %s: error %.3e\n", name, e);
    EXPECT_LT(e, 1e-5) << name;
  }
}

}  // namespace
