// The poiseuille kind's lattice set-up and its profile analysis (analytic
// solution: the study's eq. 18; parameters: its Table 1).
#include <gtest/gtest.h>

#include <cmath>

#include "bdl/orchestrator/case.hpp"
#include "bdl/orchestrator/lbm_link.hpp"
#include "bdl/orchestrator/poiseuille.hpp"

namespace bdl::orchestrator {
namespace {

Case table1(double h) {
  return parse_case("name: p\nkind: poiseuille\nlbm: {spacing: " + std::to_string(h) + ", tau: 0.8}\n", "t.yaml");
}

// A field whose x-velocity is f(y) in every column.
template <class F>
v1::FieldReply field_of(std::uint32_t nx, std::uint32_t ny, double h, double ox, double oy, F f) {
  v1::FieldReply r;
  r.set_nx(nx);
  r.set_ny(ny);
  r.set_spacing_m(h);
  r.mutable_origin_m()->set_x(ox);
  r.mutable_origin_m()->set_y(oy);
  for (std::uint32_t j = 0; j < ny; ++j) {
    for (std::uint32_t i = 0; i < nx; ++i) {
      const double x = ox + (i + 0.5) * h, y = oy + (j + 0.5) * h;
      r.add_ux_m_s(f(x, y));
      r.add_uy_m_s(0);
      r.add_density_kg_m3(803);
      r.add_pressure_pa(0);
    }
  }
  return r;
}

TEST(Poiseuille, AnalyticSolutionOfTable1) {
  const auto a = PoiseuilleAnalytic::of(table1(5e-3));
  // u_max = (dp / L) a^2 / (8 rho nu) = 0.0578 * 0.01 / (8 * 803 * 3e-5)
  EXPECT_NEAR(a.u_max(), 0.0578 * 0.01 / (8 * 803 * 3e-5), 1e-15);
  EXPECT_NEAR(a.u(0.05), a.u_max(), 1e-15);
  EXPECT_DOUBLE_EQ(a.u(0.0), 0.0);
  EXPECT_NEAR(a.u(0.1), 0.0, 1e-18);
}

TEST(Poiseuille, LatticeConfiguration) {
  const Case c = table1(5e-3);
  const auto cfg = poiseuille_lbm_config(c);
  const double h = 5e-3;
  EXPECT_DOUBLE_EQ(cfg.spacing_m(), h);
  EXPECT_DOUBLE_EQ(cfg.tau(), 0.8);
  EXPECT_DOUBLE_EQ(cfg.domain().x_min(), -h / 2);
  EXPECT_DOUBLE_EQ(cfg.domain().x_max(), 0.1 + h / 2);
  EXPECT_DOUBLE_EQ(cfg.domain().y_min(), 0.0);
  EXPECT_DOUBLE_EQ(cfg.domain().y_max(), 0.1);
  EXPECT_NEAR((cfg.domain().x_max() - cfg.domain().x_min()) / h, 21.0, 1e-9);  // nodes at x = 0, h, ..., L
  ASSERT_EQ(cfg.walls_size(), 2);
  EXPECT_EQ(cfg.walls(0), v1::SIDE_Y_MIN);
  EXPECT_EQ(cfg.walls(1), v1::SIDE_Y_MAX);
  EXPECT_EQ(cfg.collision(), v1::COLLISION_BGK);
  ASSERT_EQ(cfg.pressure_regions_size(), 2);
  const auto& in = cfg.pressure_regions(0);
  const auto& out = cfg.pressure_regions(1);
  EXPECT_EQ(in.name(), "inlet");
  EXPECT_EQ(in.kind(), v1::PressureRegion::KIND_RECT);
  EXPECT_DOUBLE_EQ(in.box().x_min(), -h / 2);
  EXPECT_DOUBLE_EQ(in.box().x_max(), h / 2);
  EXPECT_DOUBLE_EQ(in.pressure_pa(), 5.78e-3);
  EXPECT_EQ(out.name(), "outlet");
  EXPECT_DOUBLE_EQ(out.box().x_min(), 0.1 - h / 2);
  EXPECT_DOUBLE_EQ(out.box().x_max(), 0.1 + h / 2);
  EXPECT_DOUBLE_EQ(out.pressure_pa(), 0.0);
  EXPECT_DOUBLE_EQ(cfg.expected_velocity_m_s(), PoiseuilleAnalytic::of(c).u_max());
  EXPECT_DOUBLE_EQ(cfg.characteristic_length_m(), 0.1);
  EXPECT_EQ(cfg.threads(), 1u);
  const Case trt = parse_case("name: p\nkind: poiseuille\nlbm: {spacing: 2e-3, collision: trt, threads: 2}\n", "t");
  EXPECT_EQ(poiseuille_lbm_config(trt).collision(), v1::COLLISION_TRT);
  EXPECT_EQ(poiseuille_lbm_config(trt).threads(), 2u);
}

TEST(Poiseuille, ExactParabolaGivesZeroError) {
  const Case c = table1(5e-3);
  const auto an = PoiseuilleAnalytic::of(c);
  const double h = 5e-3;
  const auto f = field_of(21, 20, h, -h / 2, 0.0, [&](double, double y) { return an.u(y); });
  const auto p = extract_profile(f, 0.05, an);
  ASSERT_EQ(p.size(), 20u);
  EXPECT_DOUBLE_EQ(p[0].y_m, h / 2);
  EXPECT_DOUBLE_EQ(p[19].y_m, 0.1 - h / 2);
  const auto s = profile_stats(p, an);
  EXPECT_NEAR(s.u_max_numeric, an.u_max(), 1e-12 * an.u_max());
  EXPECT_LT(s.relative_error_u_max, 1e-10);
  EXPECT_LT(s.l2_error_profile, 1e-12);
}

TEST(Poiseuille, UniformOffsetAndScaleAreMeasured) {
  const Case c = table1(2e-3);
  const auto an = PoiseuilleAnalytic::of(c);
  const double h = 2e-3, d = 1e-5;
  // Parabola scaled by 1.01 plus a uniform slip d: the centreline value is exact.
  const auto f = field_of(51, 50, h, -h / 2, 0.0, [&](double, double y) { return 1.01 * an.u(y) + d; });
  const auto p = extract_profile(f, 0.05, an);
  const auto s = profile_stats(p, an);
  EXPECT_NEAR(s.u_max_numeric, 1.01 * an.u_max() + d, 1e-12);
  EXPECT_NEAR(s.relative_error_u_max, (0.01 * an.u_max() + d) / an.u_max(), 1e-9);
  EXPECT_GT(s.l2_error_profile, 0.01);
}

TEST(Poiseuille, ColumnNearestTheMiddle) {
  const auto an = PoiseuilleAnalytic::of(table1(5e-3));
  const double h = 1.0;
  // u = x: the column at x = 2 (cells centred at 0, 1, 2, ...).
  const auto f = field_of(5, 3, h, -0.5, 0.0, [](double x, double) { return x; });
  EXPECT_DOUBLE_EQ(extract_profile(f, 2.0, an)[1].u_numeric_m_s, 2.0);
  EXPECT_DOUBLE_EQ(extract_profile(f, 2.3, an)[1].u_numeric_m_s, 2.0);
  // Half-way between two columns: their mean.
  EXPECT_DOUBLE_EQ(extract_profile(f, 2.5, an)[1].u_numeric_m_s, 2.5);
}

TEST(Poiseuille, QuadraticThroughTheThreeNearestCells) {
  std::vector<ProfileSample> p;
  for (int j = 0; j < 6; ++j) {
    const double y = j + 0.5;
    p.push_back(ProfileSample{y, 3.0 - 0.5 * (y - 3.0) * (y - 3.0), 0});
  }
  EXPECT_DOUBLE_EQ(quadratic_at(p, 3.0), 3.0);
  p[0].u_numeric_m_s = 100;  // far away: does not take part
  EXPECT_DOUBLE_EQ(quadratic_at(p, 3.0), 3.0);
  EXPECT_THROW(quadratic_at({p[0], p[1]}, 1.0), RunError);
}

}  // namespace
}  // namespace bdl::orchestrator
