// `orchestrator run` end to end against a stand-in lbm_server (a bdl.v1
// server in a thread that answers with an exact parabola), and its failure
// paths: a server that dies, a server that hangs, a signal, no steady state.
#include <gtest/gtest.h>

#include "bdl/test/files.hpp"
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "bdl/orchestrator/case.hpp"
#include "bdl/orchestrator/commands.hpp"
#include "bdl/orchestrator/poiseuille.hpp"
#include "bdl/orchestrator/signals.hpp"
#include "bdl/protocol/transport.hpp"

namespace bdl::orchestrator {
namespace {

namespace fs = std::filesystem;

using test::slurp;

class TempDir : public test::TempDir {
 public:
  TempDir() : test::TempDir("bdl-orch") {}
};

// A stand-in for lbm_server: the relative change decays as 1e-3 exp(-step / 400).
class FakeLbm {
 public:
  std::function<void(int advance_calls)> on_advance;  // hook for failure tests
  std::atomic<int> advances{0};
  std::atomic<bool> shut_down{false};

  explicit FakeLbm(const fs::path& dir) : endpoint_("ipc://" + (dir / "fake.sock").string()) {
    server_ = std::make_unique<protocol::Server>(context_, endpoint_, protocol::ServerOptions{"fake", 1 << 26,
                                                                                           std::chrono::milliseconds(20)});
    thread_ = std::thread([this] { server_->serve([this](const v1::Request& q, v1::Reply& r) { return handle(q, r); }); });
  }
  ~FakeLbm() {
    server_->stop();
    thread_.join();
  }
  const std::string& endpoint() const { return endpoint_; }

 private:
  bool handle(const v1::Request& q, v1::Reply& r) {
    r.Clear();
    switch (q.body_case()) {
      case v1::Request::kHello:
        r.mutable_hello()->set_protocol_version(protocol::kProtocolVersion);
        r.mutable_hello()->set_role(v1::ROLE_LBM_SERVER);
        r.mutable_hello()->set_software_version("fake 1");
        return true;
      case v1::Request::kConfigureLbm: {
        cfg_ = q.configure_lbm();
        const double h = cfg_.spacing_m();
        auto* c = r.mutable_configured();
        c->set_nx(static_cast<std::uint32_t>(std::lround((cfg_.domain().x_max() - cfg_.domain().x_min()) / h)));
        c->set_ny(static_cast<std::uint32_t>(std::lround((cfg_.domain().y_max() - cfg_.domain().y_min()) / h)));
        dt_ = (cfg_.tau() - 0.5) * h * h / (3 * cfg_.viscosity_m2_s());
        c->set_dt_s(dt_);
        c->set_lattice_speed_m_s(h / dt_);
        c->set_expected_mach(cfg_.expected_velocity_m_s() / (h / dt_ / std::sqrt(3.0)));
        c->set_reynolds(cfg_.expected_velocity_m_s() * cfg_.characteristic_length_m() / cfg_.viscosity_m2_s());
        nx_ = c->nx();
        ny_ = c->ny();
        return true;
      }
      case v1::Request::kAdvance: {
        const int n = ++advances;
        if (on_advance) on_advance(n);
        step_ += q.advance().steps();
        auto* s = r.mutable_status();
        s->set_step(step_);
        s->set_time_s(static_cast<double>(step_) * dt_);
        s->set_max_mach(0.05);
        s->set_fluid_mass_kg(1.0);
        s->set_relative_change(1e-3 * std::exp(-static_cast<double>(step_) / 400.0));
        return true;
      }
      case v1::Request::kField: {
        auto* f = r.mutable_field();
        const double h = cfg_.spacing_m();
        f->set_nx(nx_);
        f->set_ny(ny_);
        f->set_spacing_m(h);
        f->mutable_origin_m()->set_x(cfg_.domain().x_min());
        f->mutable_origin_m()->set_y(cfg_.domain().y_min());
        f->set_step(step_);
        f->set_time_s(static_cast<double>(step_) * dt_);
        const double dp = cfg_.pressure_regions(0).pressure_pa();
        const double L = cfg_.pressure_regions(1).box().x_min() + h / 2;
        const double a = cfg_.domain().y_max();
        const double mu = cfg_.density_kg_m3() * cfg_.viscosity_m2_s();
        for (std::uint32_t j = 0; j < ny_; ++j) {
          for (std::uint32_t i = 0; i < nx_; ++i) {
            const double y = (j + 0.5) * h;
            f->add_ux_m_s(1.02 * dp / L * y * (a - y) / (2 * mu));  // 2 % too fast
            f->add_uy_m_s(0);
            f->add_density_kg_m3(cfg_.density_kg_m3());
            f->add_pressure_pa(0);
            f->add_solid_fraction(0);
          }
        }
        return true;
      }
      case v1::Request::kShutdown:
        r.mutable_ack();
        shut_down = true;
        return false;
      default:
        protocol::set_error(r, v1::Error::CODE_BAD_STATE, "fake: not supported");
        return true;
    }
  }

  protocol::Context context_;
  std::string endpoint_;
  std::unique_ptr<protocol::Server> server_;
  std::thread thread_;
  v1::LbmConfig cfg_;
  double dt_ = 0;
  std::uint64_t step_ = 0;
  std::uint32_t nx_ = 0, ny_ = 0;
};

fs::path write_case(const fs::path& dir, const std::string& text) {
  const fs::path p = dir / "case.in.yaml";
  std::ofstream(p) << text;
  return p;
}

const char* kCase =
    "name: fake_run\n"
    "kind: poiseuille\n"
    "lbm: {spacing: 5.0e-3, tau: 0.8}\n"
    "output: {every: 1000}\n";

nlohmann::json summary_of(const fs::path& out) { return nlohmann::json::parse(slurp(out / "summary.json")); }

TEST(Run, PoiseuilleAgainstAStandInServerWritesEveryOutput) {
  TempDir tmp;
  FakeLbm fake(tmp.path());
  RunOptions o;
  o.case_path = write_case(tmp.path(), kCase).string();
  o.out_dir = (tmp.path() / "out").string();
  o.lbm_endpoint = fake.endpoint();
  o.overrides = {"lbm.collision=trt"};
  // A stale file of an earlier run must not survive.
  fs::create_directories(o.out_dir);
  std::ofstream(tmp.path() / "out" / "profile.csv") << "stale\n";
  ASSERT_EQ(run_command(o), 0);
  EXPECT_TRUE(fake.shut_down);

  const fs::path out = o.out_dir;
  const auto s = summary_of(out);
  EXPECT_EQ(s["status"], "ok");
  EXPECT_EQ(s["kind"], "poiseuille");
  EXPECT_EQ(s["name"], "fake_run");
  EXPECT_FALSE(s.contains("error"));
  const Case c = load_case(o.case_path, o.overrides);
  const double u_max = PoiseuilleAnalytic::of(c).u_max();
  EXPECT_NEAR(s["u_max_analytic"].get<double>(), u_max, 1e-15);
  EXPECT_NEAR(s["u_max_numeric"].get<double>(), 1.02 * u_max, 1e-12);
  EXPECT_NEAR(s["relative_error_u_max"].get<double>(), 0.02, 1e-9);
  EXPECT_NEAR(s["l2_error_profile"].get<double>(), 0.02, 1e-9);
  // 1e-3 exp(-n / 400) < 1e-9 from n = 5527 on; chunks end on multiples of output.every.
  EXPECT_GE(s["steps"].get<int>(), 5527);
  EXPECT_LT(s["steps"].get<int>(), 5527 + 2000);
  EXPECT_GE(s["wall_time_s"].get<double>(), 0.0);
  const auto& n = s["numerics"];
  EXPECT_EQ(n["nx"], 21);
  EXPECT_EQ(n["ny"], 20);
  EXPECT_DOUBLE_EQ(n["h_m"].get<double>(), 5e-3);
  EXPECT_DOUBLE_EQ(n["tau"].get<double>(), 0.8);
  EXPECT_EQ(n["collision"], "trt");
  EXPECT_DOUBLE_EQ(n["max_mach"].get<double>(), 0.05);
  EXPECT_NEAR(n["dt_lb_s"].get<double>(), 0.3 * 25e-6 / 9e-5, 1e-12);
  EXPECT_TRUE(n["dt_dem_s"].is_null());
  EXPECT_TRUE(n["n_sub"].is_null());
  EXPECT_TRUE(n.contains("reynolds"));
  EXPECT_TRUE(n.contains("lattice_speed_m_s"));
  EXPECT_EQ(s["versions"]["protocol"], protocol::kProtocolVersion);
  EXPECT_EQ(s["versions"]["bdl"], version());
  // The commit of the build: 12 hex digits, maybe "-dirty", or "unknown".
  const std::string build = s["versions"]["build"].get<std::string>();
  EXPECT_EQ(build, build_id());
  EXPECT_TRUE(build == "unknown" || (build.size() >= 12 && build.find_first_not_of("0123456789abcdef") >= 12)) << build;
  EXPECT_EQ(s["versions"]["lbm_server"], "fake 1");

  const std::string profile = slurp(out / "profile.csv");
  EXPECT_EQ(profile.rfind("y,u_numeric,u_analytic\n", 0), 0u);
  EXPECT_EQ(std::count(profile.begin(), profile.end(), '\n'), 21);

  Case as_run = load_case((out / "case.yaml").string());
  EXPECT_EQ(as_run.lbm.collision, Collision::trt);
  EXPECT_EQ(as_run.output.dir, o.out_dir);  // --out is recorded
  Case expected = c;
  expected.output.dir = o.out_dir;
  EXPECT_EQ(as_run, expected);

  const std::string ts = slurp(out / "timeseries.csv");
  EXPECT_EQ(ts.rfind("cycle,time,confining_stress,pressure_difference,produced,", 0), 0u) << ts;
  EXPECT_NE(ts.find("\n1000,"), std::string::npos) << ts;
  EXPECT_EQ(slurp(out / "events.csv"), "cycle,event,particle,x,y,detail\n");
  EXPECT_TRUE(fs::exists(out / "vtk" / "fluid.pvd"));
}

TEST(Run, NoSteadyStateIsAFailureWithASummary) {
  TempDir tmp;
  FakeLbm fake(tmp.path());
  RunOptions o;
  o.case_path = write_case(tmp.path(), kCase).string();
  o.out_dir = (tmp.path() / "out").string();
  o.lbm_endpoint = fake.endpoint();
  o.overrides = {"poiseuille.max_steps=1500"};
  EXPECT_EQ(run_command(o), 1);
  const auto s = summary_of(o.out_dir);
  EXPECT_EQ(s["status"], "failed");
  EXPECT_NE(s["error"].get<std::string>().find("did not reach steady state"), std::string::npos) << s.dump();
  EXPECT_EQ(s["steps"], 1500);
  EXPECT_TRUE(fs::exists(fs::path(o.out_dir) / "case.yaml"));
  EXPECT_FALSE(fs::exists(fs::path(o.out_dir) / "profile.csv"));
}

TEST(Run, AServerThatDiesIsReportedWithItsExitStatus) {
  TempDir tmp;
  RunOptions o;
  o.case_path = write_case(tmp.path(), kCase).string();
  o.out_dir = (tmp.path() / "out").string();
  o.lbm_server_program = "/bin/false";  // exits 1 at once, whatever its arguments
  EXPECT_EQ(run_command(o), 1);
  const auto s = summary_of(o.out_dir);
  EXPECT_EQ(s["status"], "failed");
  const std::string e = s["error"];
  EXPECT_NE(e.find("lbm_server exited with status 1"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(fs::path(o.out_dir) / "lbm.sock"));
  EXPECT_TRUE(fs::exists(fs::path(o.out_dir) / "lbm_server.log"));
}

TEST(Run, AHungServerTimesOutByName) {
  TempDir tmp;
  FakeLbm fake(tmp.path());
  fake.on_advance = [](int n) {
    if (n == 2) std::this_thread::sleep_for(std::chrono::milliseconds(800));
  };
  RunOptions o;
  o.case_path = write_case(tmp.path(), kCase).string();
  o.out_dir = (tmp.path() / "out").string();
  o.lbm_endpoint = fake.endpoint();
  o.request_timeout = std::chrono::milliseconds(300);
  EXPECT_EQ(run_command(o), 1);
  const std::string e = summary_of(o.out_dir)["error"];
  EXPECT_NE(e.find("lbm_server did not answer within 300 ms"), std::string::npos) << e;
}

TEST(Run, ASignalStopsTheRun) {
  TempDir tmp;
  FakeLbm fake(tmp.path());
  fake.on_advance = [](int n) {
    if (n == 3) raise_stop_signal_for_test(SIGTERM);
  };
  RunOptions o;
  o.case_path = write_case(tmp.path(), kCase).string();
  o.out_dir = (tmp.path() / "out").string();
  o.lbm_endpoint = fake.endpoint();
  EXPECT_EQ(run_command(o), 128 + SIGTERM);
  const auto s = summary_of(o.out_dir);
  EXPECT_EQ(s["status"], "failed");
  EXPECT_EQ(s["error"], "interrupted by SIGTERM");
}

TEST(Run, AnUnreadableLiggghtsScriptStartsNothing) {
  TempDir tmp;
  RunOptions o;
  o.case_path = write_case(tmp.path(), "name: b\nkind: sand_production\ndem: {backend: liggghts, particles: {shape: "
                                       "{circle: true}}, liggghts: {script: no/such/ring.in}}\noutput: {dir: " +
                                           (tmp.path() / "out").string() + "}\n")
                    .string();
  testing::internal::CaptureStderr();
  EXPECT_EQ(run_command(o), 1);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(err, "orchestrator: error: dem.liggghts.script: cannot read 'no/such/ring.in'\n");
  EXPECT_FALSE(fs::exists(tmp.path() / "out"));  // nothing started, nothing written
}

TEST(Run, AnInvalidCaseStartsNothing) {
  TempDir tmp;
  RunOptions o;
  o.case_path = write_case(tmp.path(), std::string(kCase) + "bogus: 1\n").string();
  o.out_dir = (tmp.path() / "out").string();
  testing::internal::CaptureStderr();
  EXPECT_EQ(run_command(o), 1);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find(":5: key 'bogus': unknown key"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(tmp.path() / "out"));
}

}  // namespace
}  // namespace bdl::orchestrator
