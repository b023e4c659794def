// The real `orchestrator` and `lbm_server` executables as separate processes:
// a whole poiseuille run, a refused configuration, an external server, a
// signal mid-run, a sweep, and the report of one run and of a folder of runs.
// (Physics accuracy is the validation suite's.)
#include <gtest/gtest.h>

#include "bdl/test/files.hpp"
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>
#include <vector>

#include "bdl/orchestrator/child_process.hpp"

namespace bdl::orchestrator {
namespace {

namespace fs = std::filesystem;

const std::string kOrchestrator = BDL_ORCHESTRATOR_EXE;
const std::string kLbmServer = BDL_LBM_SERVER_EXE;
const fs::path kSource = BDL_SOURCE_DIR;

using test::slurp;

class TempDir : public test::TempDir {
 public:
  TempDir() : test::TempDir("bdl-orch-it") {}
};

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

struct Result {
  ExitStatus status;
  std::string out, err;
};

// Runs orchestrator ARGS in `cwd`, standard output and error captured apart.
ChildProcess start(const fs::path& cwd, const std::string& args, const fs::path& out, const fs::path& err) {
  SpawnOptions so;
  so.program = "/bin/sh";
  so.args = {"-c", "cd " + quote(cwd.string()) + " && exec " + quote(kOrchestrator) + " " + args + " >" +
                       quote(out.string()) + " 2>" + quote(err.string())};
  return ChildProcess::spawn(so);
}

Result run(const fs::path& cwd, const std::string& args) {
  const fs::path out = cwd / "stdout.txt", err = cwd / "stderr.txt";
  auto c = start(cwd, args, out, err);
  Result r{c.wait(), "", ""};
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

nlohmann::json summary(const fs::path& dir) { return nlohmann::json::parse(slurp(dir / "summary.json")); }

// Starts orchestrator ARGS in `cwd`, waits (up to `tries` x 25 ms) for
// `progress` on its standard output, sends SIGTERM and checks that it ends
// as an interrupted run does: exit code 128 + SIGTERM and one line saying so.
void interrupt_when(const fs::path& cwd, const std::string& args, const std::string& progress, int tries,
                    std::chrono::seconds wait) {
  const fs::path out = cwd / "stdout.txt", err = cwd / "stderr.txt";
  auto c = start(cwd, args, out, err);
  for (int i = 0; i < tries && slurp(out).find(progress) == std::string::npos; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  c.send_signal(SIGTERM);
  const auto st = c.wait_for(wait);
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->code, 128 + SIGTERM) << st->describe() << slurp(err);
  EXPECT_EQ(slurp(err), "orchestrator: error: interrupted by SIGTERM\n");
}

std::string ci_case() { return quote((kSource / "cases/ci/poiseuille.yaml").string()); }

// A process whose command line holds `needle` (not the shell that started
// it), or 0. A zombie's command line is empty: it has exited.
pid_t process_mentioning(const std::string& needle) {
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string cmd = slurp(e.path() / "cmdline");
    if (cmd.find(needle) != std::string::npos && cmd.find("/bin/sh") == std::string::npos)
      return static_cast<pid_t>(std::stol(e.path().filename().string()));
  }
  return 0;
}

bool any_process_mentions(const std::string& needle) { return process_mentioning(needle) != 0; }

// State and parent of a process from /proc/PID/stat (after the name in
// brackets, which may hold spaces); state 0 if there is no such process.
struct ProcStat {
  char state = 0;
  int ppid = 0;
};
ProcStat proc_stat(const fs::path& proc_dir) {
  const std::string stat = slurp(proc_dir / "stat");
  ProcStat ps;
  const auto close = stat.rfind(')');
  if (close == std::string::npos || std::sscanf(stat.c_str() + close + 1, " %c %d", &ps.state, &ps.ppid) != 2)
    return {};
  return ps;
}

std::vector<pid_t> children_of(pid_t parent) {
  std::vector<pid_t> kids;
  for (const auto& e : fs::directory_iterator("/proc"))
    if (proc_stat(e.path()).ppid == parent) kids.push_back(static_cast<pid_t>(std::stol(e.path().filename().string())));
  return kids;
}

// Exists and is not a zombie (which has exited, whoever reaps it).
bool runs(pid_t pid) {
  const char state = proc_stat("/proc/" + std::to_string(pid)).state;
  return state != 0 && state != 'Z';
}

// Kills the orchestrator outright (SIGKILL: nothing of its own runs) and
// expects both servers of the run folder `out` gone within 3 s, with their
// ipc:// socket files (a next run removes stale ones in the run folder, but
// not those of the short paths in /tmp).
void kill_and_expect_no_server_left(ChildProcess& orchestrator, const fs::path& out) {
  orchestrator.send_signal(SIGKILL);
  const auto st = orchestrator.wait_for(std::chrono::seconds(10));
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->signal, SIGKILL) << st->describe();
  const auto left = [&] {
    return any_process_mentions((out / "dem.sock").string()) || any_process_mentions((out / "lbm.sock").string());
  };
  for (int i = 0; i < 120 && left(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(25));
  EXPECT_FALSE(left()) << "a server still runs 3 s after its orchestrator was killed";
  EXPECT_FALSE(fs::exists(out / "dem.sock"));
  EXPECT_FALSE(fs::exists(out / "lbm.sock"));
}

TEST(Orchestrator, RunsTheCiPoiseuilleCase) {
  TempDir tmp;
  const fs::path out = tmp.path() / "poi";
  const auto r = run(tmp.path(), "run " + ci_case() + " --out " + quote(out.string()));
  ASSERT_TRUE(r.status.success()) << r.status.describe() << "\n" << r.err << r.out;
  EXPECT_EQ(r.err, "");
  const auto s = summary(out);
  EXPECT_EQ(s["status"], "ok");
  EXPECT_EQ(s["kind"], "poiseuille");
  EXPECT_EQ(s["numerics"]["nx"], 21);
  EXPECT_EQ(s["numerics"]["ny"], 20);
  const double err = s["relative_error_u_max"];
  EXPECT_TRUE(err >= 0 && err < 0.2) << err;  // accuracy itself is checked by tests/validation
  EXPECT_GT(s["steps"].get<long>(), 1000);
  for (const char* f : {"case.yaml", "profile.csv", "timeseries.csv", "events.csv", "lbm_server.log", "vtk/fluid.pvd"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  EXPECT_FALSE(fs::exists(out / "lbm.sock"));
  EXPECT_FALSE(any_process_mentions((out / "lbm.sock").string()));
  // The recorded case validates and runs the same.
  const auto v = run(tmp.path(), "validate " + quote((out / "case.yaml").string()));
  EXPECT_TRUE(v.status.success()) << v.err;
  EXPECT_EQ(v.out, (out / "case.yaml").string() + ": ok (kind poiseuille)\n");
}

TEST(Orchestrator, ARefusedConfigurationFailsWithOneLine) {
  TempDir tmp;
  const fs::path out = tmp.path() / "poi";
  // tau = 0.95 puts the expected Mach number above 0.1 at h = 5 mm.
  const auto r = run(tmp.path(), "run " + ci_case() + " --out " + quote(out.string()) + " --set lbm.tau=0.95");
  EXPECT_EQ(r.status.code, 1) << r.status.describe();
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("Mach"), std::string::npos) << r.err;
  const auto s = summary(out);
  EXPECT_EQ(s["status"], "failed");
  EXPECT_NE(s["error"].get<std::string>().find("Mach"), std::string::npos);
  EXPECT_FALSE(any_process_mentions((out / "lbm.sock").string()));
}

// Lattice settings refused by the Mach check end a sand production run before
// the specimen is prepared (at the study's scale the preparation takes 25 s
// or more): no specimen in the summary, no preparation in the progress.
TEST(Orchestrator, ASandProductionRunWithARefusedLatticeEndsBeforeThePreparation) {
  TempDir tmp;
  const fs::path out = tmp.path() / "sp";
  // tau = 1.5 puts the expected Mach number at 0.19 at the case's h = 0.2 mm.
  const auto r = run(tmp.path(), "run " + quote((kSource / "cases/ci/sand_production_unbonded.yaml").string()) +
                                     " --out " + quote(out.string()) + " --set lbm.tau=1.5");
  EXPECT_EQ(r.status.code, 1) << r.status.describe();
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("Mach"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("preparing a ring"), std::string::npos) << r.out;
  const auto s = summary(out);
  EXPECT_EQ(s["status"], "failed");
  EXPECT_FALSE(s.contains("specimen")) << s.dump(2);
  EXPECT_FALSE(any_process_mentions((out / "lbm.sock").string()));
  EXPECT_FALSE(any_process_mentions((out / "dem.sock").string()));
}

// The servers an orchestrator started go with it when it is killed outright
// (SIGKILL: nothing of its own runs), even in the middle of a long request:
// here the preparation of the study's ring, some 25 s of dem_adapter's, with
// the lattice already configured. Nobody is left to read their answer, and a
// server left running keeps its endpoint in the run folder.
TEST(Orchestrator, TheServersOfAKilledOrchestratorDoNotOutliveIt) {
  TempDir tmp;
  const fs::path out = tmp.path() / "b1h20";
  const fs::path so = tmp.path() / "stdout.txt", se = tmp.path() / "stderr.txt";
  auto c = start(tmp.path(), "run " + quote((kSource / "cases/twhc/B1H20.yaml").string()) + " --out " +
                                 quote(out.string()),
                 so, se);
  for (int i = 0; i < 1200 && slurp(so).find("preparing a ring") == std::string::npos; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  ASSERT_NE(slurp(so).find("preparing a ring"), std::string::npos) << slurp(so) << slurp(se);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // well into the preparation
  ASSERT_TRUE(any_process_mentions((out / "dem.sock").string()));
  kill_and_expect_no_server_left(c, out);  // 3 s, against a preparation of 25 s
}

// The same with the LIGGGHTS backend, killed while the coupled run steps:
// its dem_adapter initialises MPI (and starts Open MPI's singleton helper)
// after installing the stop handlers, so that MPI might have taken SIGTERM
// over; it has not, and nothing of the run is left.
TEST(Orchestrator, TheServersOfAKilledOrchestratorDoNotOutliveItWithTheLiggghtsBackend) {
  if (!BDL_HAVE_LIGGGHTS) GTEST_SKIP() << "built without libliggghts-dev";
  TempDir tmp;
  const fs::path out = tmp.path() / "lg";
  const fs::path so = tmp.path() / "stdout.txt", se = tmp.path() / "stderr.txt";
  auto c = start(tmp.path(),
                 "run " + quote((kSource / "cases/ci/sand_production_unbonded.yaml").string()) + " --out " +
                     quote(out.string()) + " --set dem.backend=liggghts --set dem.liggghts.script=" +
                     quote((kSource / "cases/liggghts/monolayer_2d.in").string()),
                 so, se);
  // The first progress line of a stage comes once the two solvers exchange.
  for (int i = 0; i < 2400 && slurp(so).find("sand production: stage") == std::string::npos; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  ASSERT_NE(slurp(so).find("sand production: stage"), std::string::npos) << slurp(so) << slurp(se);
  const pid_t adapter = process_mentioning((out / "dem.sock").string());
  ASSERT_NE(adapter, 0);
  const std::vector<pid_t> helpers = children_of(adapter);  // Open MPI's orted, if it started one
  kill_and_expect_no_server_left(c, out);
  // The helper notices its parent's end by itself, a moment later.
  const auto any_helper = [&] { return std::any_of(helpers.begin(), helpers.end(), runs); };
  for (int i = 0; i < 120 && any_helper(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(25));
  for (const pid_t h : helpers) EXPECT_FALSE(runs(h)) << "dem_adapter's child " << h << " outlived it by 3 s";
}

// A flow the lattice cannot carry (Mach above 0.3) ends a sand production
// run as failed, with what it failed in kept: the last row, a last fluid and
// particle snapshot, the interrupted stage (outside `stages`, which a sweep
// reads as completed levels) and the numerics. 30 kPa across a 150-disc ring
// passes Mach 0.3 within a few hundred cycles on the study's lattice time
// step (tau = 0.521, BGK), which the test therefore sets; at tau = 0.5105 the
// lattice carried it (Mach 0.28), and the case's own tau is lower still.
TEST(Orchestrator, AFlowTheLatticeCannotCarryEndsTheRunWithItsLastState) {
  TempDir tmp;
  const fs::path out = tmp.path() / "sp";
  const auto r = run(tmp.path(), "run " + quote((kSource / "cases/ci/sand_production_unbonded.yaml").string()) +
                                     " --out " + quote(out.string()) +
                                     " --set dem.particles.count=150 --set dem.specimen.outer_radius=0.018"
                                     " --set dem.specimen.cavity_diameter=0.006 --set 'schedule.confining_stress=[25e3]'"
                                     " --set 'schedule.pressure_ramp=[30e3]' --set output.snapshot_every=100000"
                                     " --set lbm.tau=0.521 --set lbm.collision=bgk");
  EXPECT_EQ(r.status.code, 1) << r.status.describe() << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("the lattice cannot carry this flow"), std::string::npos) << r.err;
  const auto s = summary(out);
  EXPECT_EQ(s["status"], "failed");
  EXPECT_GT(s["numerics"]["max_mach"].get<double>(), 0.3);
  EXPECT_TRUE(s["stages"].empty());
  ASSERT_TRUE(s.contains("interrupted_stage")) << s.dump(2);
  const auto& st = s["interrupted_stage"];
  EXPECT_EQ(st["stress"].get<double>(), 25e3);
  EXPECT_GT(st["cycles_run"].get<std::uint64_t>(), 0u);
  EXPECT_EQ(st["cycles_run"].get<std::uint64_t>(), s["cycles"].get<std::uint64_t>());
  EXPECT_GT(s["steps"].get<std::uint64_t>(), s["cycles"].get<std::uint64_t>());  // the preparation's too
  EXPECT_NE(st["ended_by"].get<std::string>().find("Mach"), std::string::npos);
  EXPECT_EQ(st["cause"], "lattice");
  EXPECT_TRUE(st["fluid_mass_drift"].is_null()) << st.dump();  // the segment never reached its second half
  // No bonds, so no break: the zone radii are empty, not 0 (a break at the centre).
  EXPECT_TRUE(st["r_tensile"].is_null()) << st.dump();
  EXPECT_TRUE(st["r_shear"].is_null()) << st.dump();
  // The last row and the last snapshots are the state of the exchange in
  // which the Mach number passed 0.3 (dem_adapter ends the request there).
  std::istringstream csv(slurp(out / "timeseries.csv"));
  std::string line, last;
  while (std::getline(csv, line)) last = line;
  const std::string end_cycle = last.substr(0, last.find(','));
  const std::string stem = std::string(10 - end_cycle.size(), '0') + end_cycle;
  EXPECT_TRUE(fs::exists(out / "vtk" / ("particles_" + stem + ".vtp"))) << last;
  EXPECT_TRUE(fs::exists(out / "vtk" / ("fluid_" + stem + ".vti"))) << last;
  EXPECT_FALSE(any_process_mentions((out / "lbm.sock").string()));
}

TEST(Orchestrator, ConnectsToAServerGivenWithLbm) {
  TempDir tmp;
  const std::string endpoint = "ipc://" + (tmp.path() / "external.sock").string();
  SpawnOptions so;
  so.program = kLbmServer;
  so.args = {"--bind", endpoint};
  so.output_path = (tmp.path() / "external.log").string();
  auto server = ChildProcess::spawn(so);
  const fs::path out = tmp.path() / "poi";
  const auto r = run(tmp.path(), "run " + ci_case() + " --out " + quote(out.string()) + " --lbm " + quote(endpoint));
  ASSERT_TRUE(r.status.success()) << r.err;
  EXPECT_EQ(summary(out)["status"], "ok");
  EXPECT_FALSE(fs::exists(out / "lbm_server.log"));  // not ours to start
  // The orchestrator sent Shutdown: the server ends by itself.
  const auto st = server.wait_for(std::chrono::seconds(10));
  ASSERT_TRUE(st.has_value());
  EXPECT_TRUE(st->success()) << st->describe();
}

TEST(Orchestrator, SigtermStopsTheRunAndTheServer) {
  TempDir tmp;
  const fs::path out = tmp.path() / "poi";
  // h = 1 mm takes seconds to reach the steady state; the signal comes once
  // the run is under way (its first progress line).
  interrupt_when(tmp.path(),
                 "run " + quote((kSource / "cases/poiseuille/bgk_h1mm.yaml").string()) + " --out " +
                     quote(out.string()),
                 "poiseuille: step", 200, std::chrono::seconds(20));
  ASSERT_FALSE(::testing::Test::HasFatalFailure());
  EXPECT_EQ(summary(out)["status"], "failed");
  EXPECT_FALSE(fs::exists(out / "lbm.sock"));
  EXPECT_FALSE(any_process_mentions((out / "lbm.sock").string()));
}

// A sand production run stopped by a signal keeps, as one that fails, the
// stage it was cut short in (outside `stages`) and how far it got, and its
// grain count still adds up.
TEST(Orchestrator, SigtermKeepsTheSandProductionStageItCutShort) {
  TempDir tmp;
  const fs::path out = tmp.path() / "sp";
  // The first progress line comes after the first exchange of the stage.
  interrupt_when(tmp.path(),
                 "run " + quote((kSource / "cases/ci/sand_production_unbonded.yaml").string()) + " --out " +
                     quote(out.string()) +
                     " --set dem.particles.count=150 --set dem.specimen.outer_radius=0.018"
                     " --set dem.specimen.cavity_diameter=0.006 --set 'schedule.confining_stress=[25e3]'"
                     " --set schedule.cycles_per_stage=1000000",
                 "sand production: stage", 2400, std::chrono::seconds(30));
  ASSERT_FALSE(::testing::Test::HasFatalFailure());
  const auto s = summary(out);
  EXPECT_EQ(s["status"], "failed");
  EXPECT_TRUE(s["stages"].empty());
  ASSERT_TRUE(s.contains("interrupted_stage")) << s.dump(2);
  const auto& is = s["interrupted_stage"];
  EXPECT_EQ(is["ended_by"], "interrupted by SIGTERM");
  EXPECT_EQ(is["cause"], "signal");
  EXPECT_EQ(is["stress"].get<double>(), 25e3);
  EXPECT_GT(is["cycles_run"].get<std::uint64_t>(), 0u);
  EXPECT_LT(is["cycles_run"].get<std::uint64_t>(), 1000000u);
  EXPECT_EQ(is["cycles_run"].get<std::uint64_t>(), s["cycles"].get<std::uint64_t>());
  EXPECT_GT(s["steps"].get<std::uint64_t>(), s["cycles"].get<std::uint64_t>());
  EXPECT_TRUE(s["numerics"].contains("max_mach"));
  EXPECT_EQ(is["produced"].get<std::uint64_t>(), s["produced_total"].get<std::uint64_t>());
  EXPECT_EQ(s["grains_remaining"].get<std::uint64_t>() + s["produced_total"].get<std::uint64_t>(),
            s["specimen"]["grains_after_drilling"].get<std::uint64_t>());
  EXPECT_FALSE(any_process_mentions((out / "lbm.sock").string()));
}

TEST(Orchestrator, SweepRunsEachCaseInItsOwnFolder) {
  TempDir tmp;
  const std::string cases = quote((kSource / "cases/poiseuille/bgk_h5mm.yaml").string()) + " " +
                            quote((kSource / "cases/poiseuille/trt_h5mm.yaml").string());
  const auto r = run(tmp.path(), "sweep " + cases + " --jobs 2");
  ASSERT_TRUE(r.status.success()) << r.err << r.out;
  for (const char* name : {"poiseuille_bgk_h5mm", "poiseuille_trt_h5mm"}) {
    const fs::path dir = tmp.path() / "results" / name;
    EXPECT_EQ(summary(dir)["status"], "ok") << name;
    EXPECT_TRUE(fs::exists(dir / "run.log"));
  }
  EXPECT_EQ(summary(tmp.path() / "results/poiseuille_trt_h5mm")["numerics"]["collision"], "trt");
  // The combined table next to the run folders: a header and a row per case.
  const std::string table = slurp(tmp.path() / "results" / "sweep.csv");
  EXPECT_EQ(table.rfind("case,dir,kind,name,status", 0), 0u) << table;
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 3) << table;
  EXPECT_NE(table.find("relative_error_u_max"), std::string::npos) << table;
  EXPECT_NE(table.find("poiseuille_trt_h5mm"), std::string::npos) << table;
  // --skip-done: both folders hold finished runs of the same cases by this
  // build, so nothing runs (run.log is not rewritten) ...
  const fs::path bgk_log = tmp.path() / "results/poiseuille_bgk_h5mm/run.log";
  const auto log_time = fs::last_write_time(bgk_log);
  const auto again = run(tmp.path(), "sweep " + cases + " --jobs 2 --skip-done");
  ASSERT_TRUE(again.status.success()) << again.err << again.out;
  EXPECT_NE(again.out.find("all 2 cases ok (0 run now, 2 done before)"), std::string::npos) << again.out;
  EXPECT_EQ(fs::last_write_time(bgk_log), log_time);
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 3);
  EXPECT_EQ(slurp(tmp.path() / "results" / "sweep.csv"), table);
  // ... except a case whose last run did not finish.
  {
    const fs::path s = tmp.path() / "results/poiseuille_trt_h5mm/summary.json";
    auto j = summary(tmp.path() / "results/poiseuille_trt_h5mm");
    j["status"] = "failed";
    std::ofstream(s) << j.dump(2);
  }
  const auto one = run(tmp.path(), "sweep " + cases + " --skip-done");
  ASSERT_TRUE(one.status.success()) << one.err << one.out;
  EXPECT_NE(one.out.find("runs again: its last run is failed"), std::string::npos) << one.out;
  EXPECT_NE(one.out.find("all 2 cases ok (1 run now, 1 done before)"), std::string::npos) << one.out;
  EXPECT_EQ(summary(tmp.path() / "results/poiseuille_trt_h5mm")["status"], "ok");
  EXPECT_EQ(fs::last_write_time(bgk_log), log_time);
  // A failing case makes the sweep fail; a changed case is not "done".
  const auto bad = run(tmp.path(), "sweep " + cases + " --skip-done --set lbm.tau=0.95");
  EXPECT_EQ(bad.status.code, 1);
  EXPECT_NE(bad.err.find("2 of 2 cases failed"), std::string::npos) << bad.err;
  EXPECT_NE(bad.out.find("runs again: the case differs from the one it ran"), std::string::npos) << bad.out;
}

// --skip-done reads the script a LIGGGHTS case names, as its run would: one it
// cannot read makes the case run again, and the run says why.
TEST(Orchestrator, SweepSkipDoneRunsACaseWhoseLiggghtsScriptIsUnreadable) {
  TempDir tmp;
  const std::string lg = " --set dem.backend=liggghts --set dem.liggghts.script=no/such/script.in";
  fs::create_directories(tmp.path() / "results" / "ci_sedimentation");
  const auto r = run(tmp.path(), "sweep " + quote((kSource / "cases/ci/sedimentation.yaml").string()) +
                                     " --skip-done" + lg);
  EXPECT_EQ(r.status.code, 1) << r.err << r.out;
  EXPECT_NE(r.out.find("runs again: cannot read its LIGGGHTS script 'no/such/script.in'"), std::string::npos)
      << r.out;
  EXPECT_NE(slurp(tmp.path() / "results/ci_sedimentation/run.log").find("cannot read 'no/such/script.in'"),
            std::string::npos);
}

// A fake finished biaxial run folder: a stress-strain curve (peak `q_peak`
// at 1.5 %, softening for the bonded ones) and its summary. `bond_in_summary`
// false leaves the grouping keys out of summary.json (runs written before
// them): the report then reads case.yaml.
void fake_biaxial_run(const fs::path& dir, double sigma3, const char* bond, double q_peak, bool bond_in_summary = true) {
  fs::create_directories(dir);
  std::ofstream csv(dir / "stress_strain.csv");
  csv << "axial_strain,deviatoric_stress,volumetric_strain\n";
  const bool bonded = std::string(bond) != "null";
  for (int k = 0; k <= 40; ++k) {
    const double e = 0.0025 * k;
    const double q = e <= 0.015 ? q_peak * e / 0.015 : q_peak * (bonded ? 0.6 + 0.4 * std::exp(-(e - 0.015) / 0.01) : 1.0);
    csv << e << ',' << q << ',' << 0.1 * e - 2.0 * e * e << '\n';
  }
  nlohmann::json s = {{"kind", "biaxial"}, {"name", dir.filename().string()}, {"status", "ok"},
                      {"peak_deviatoric_stress", q_peak}, {"axial_strain_at_peak", 0.015}};
  if (bond_in_summary) {
    s["confining_stress"] = sigma3;
    s["bond_tensile_strength"] = bonded ? nlohmann::json(std::stod(bond)) : nlohmann::json(nullptr);
  }
  std::ofstream(dir / "summary.json") << s.dump(2);
  std::ofstream(dir / "case.yaml") << "name: " << dir.filename().string() << "\nkind: biaxial\ndem:\n  bond: "
                                   << (bonded ? std::string("{tensile_strength: ") + bond + ", shear_strength: " + bond + "}"
                                              : std::string("null"))
                                   << "\nbiaxial: {confining_stress: " << sigma3 << "}\n";
}

bool python_with_matplotlib() {
  return std::system("/usr/bin/python3 -c 'import matplotlib, numpy' >/dev/null 2>&1") == 0;
}

TEST(Orchestrator, ReportDrawsTheStudysFig9LayoutFromAFolderOfRuns) {
  if (!python_with_matplotlib()) GTEST_SKIP() << "/usr/bin/python3 with matplotlib and numpy is not installed";
  TempDir tmp;
  const fs::path study = tmp.path() / "study";
  fake_biaxial_run(study / "U_50kPa", 50e3, "null", 100e3);
  fake_biaxial_run(study / "B5000_50kPa", 50e3, "5000", 480e3);
  fake_biaxial_run(study / "B500_100kPa", 100e3, "500", 190e3, false);  // grouped by its case.yaml
  fs::create_directories(study / "not_a_run");
  const auto r = run(tmp.path(), "report " + quote(study.string()));
  ASSERT_TRUE(r.status.success()) << r.err << r.out;
  const fs::path png = study / "stress_strain_comparison.png";
  EXPECT_NE(r.out.find(png.string()), std::string::npos) << r.out;
  ASSERT_TRUE(fs::is_regular_file(png));
  EXPECT_GT(fs::file_size(png), 10000u);
  EXPECT_EQ(slurp(png).substr(1, 3), "PNG");
  // The table: one row per run, the case.yaml run with its confinement and bond.
  const std::string table = slurp(study / "stress_strain_comparison.csv");
  EXPECT_NE(table.find("B500_100kPa,biaxial,100000,500,190000"), std::string::npos) << table;
  EXPECT_NE(table.find("U_50kPa,biaxial,50000,,100000"), std::string::npos) << table;
  // No per-run plots in multi-run mode; the single-run report is unchanged.
  EXPECT_FALSE(fs::exists(study / "U_50kPa" / "stress_strain.png"));
  const auto one = run(tmp.path(), "report " + quote((study / "U_50kPa").string()));
  ASSERT_TRUE(one.status.success()) << one.err;
  EXPECT_EQ(one.out, (study / "U_50kPa" / "stress_strain.png").string() + "\n");
  EXPECT_FALSE(fs::exists(study / "U_50kPa" / "stress_strain_comparison.png"));
}

// A folder of sand production runs: production against stress for each
// (the study's Fig. 13) and the table of initiation and catastrophic stresses.
TEST(Orchestrator, ReportComparesSandProductionRuns) {
  if (!python_with_matplotlib()) GTEST_SKIP() << "/usr/bin/python3 with matplotlib and numpy is not installed";
  TempDir tmp;
  const fs::path study = tmp.path() / "twhc";
  const auto fake = [&](const std::string& name, const std::string& stages, const std::string& cat) {
    fs::create_directories(study / name);
    std::ofstream(study / name / "summary.json")
        << "{\"kind\": \"sand_production\", \"name\": \"" << name
        << "\", \"status\": \"ok\", \"initiation_stress\": 50000, \"catastrophic_stress\": " << cat
        << ", \"produced_total\": 30, \"specimen\": {\"cavity_diameter_m\": 0.02, \"grains_after_drilling\": 1960}, "
           "\"stages\": ["
        << stages << "]}\n";
  };
  fake("UH20", R"({"stress": 50000, "produced": 10}, {"stress": 100000, "produced": 20})", "100000");
  fake("B3H20", R"({"stress": 50000, "produced": 2}, {"stress": 100000, "produced": 0})", "null");
  const auto r = run(tmp.path(), "report " + quote(study.string()));
  ASSERT_TRUE(r.status.success()) << r.err << r.out;
  EXPECT_EQ(slurp(study / "sanding_comparison.png").substr(1, 3), "PNG");
  const std::string table = slurp(study / "sanding_comparison.csv");
  EXPECT_NE(table.find("UH20,ok,0.02,1960,50000,100000,30"), std::string::npos) << table;
  EXPECT_NE(table.find("B3H20,ok,0.02,1960,50000,,30"), std::string::npos) << table;
}

// A fake finished sand production run as the orchestrator writes it: the
// cavity in summary.json, the bond only in case.yaml (`bond` 0: unbonded, no
// dem.bond), stages at 25 kPa doubling up to `highest`; a stress < 0 is null.
void fake_sand_run(const fs::path& dir, double bond, double cavity, double initiation, double catastrophic,
                   double highest = 400e3, const char* status = "ok") {
  fs::create_directories(dir);
  nlohmann::json stages = nlohmann::json::array();
  for (double s = 25e3; s <= highest; s *= 2) stages.push_back({{"stress", s}, {"produced", 1}});
  const auto stress = [](double v) { return v < 0 ? nlohmann::json(nullptr) : nlohmann::json(v); };
  const nlohmann::json s = {{"kind", "sand_production"}, {"name", dir.filename().string()}, {"status", status},
                            {"initiation_stress", stress(initiation)}, {"catastrophic_stress", stress(catastrophic)},
                            {"produced_total", 5},
                            {"specimen", {{"cavity_diameter_m", cavity}, {"grains_after_drilling", 390}}},
                            {"stages", stages}};
  std::ofstream(dir / "summary.json") << s.dump(2);
  std::ofstream yaml(dir / "case.yaml");
  yaml << "name: " << dir.filename().string() << "\nkind: sand_production\ndem:\n";
  if (bond > 0) yaml << "  bond: {tensile_strength: " << bond << ", shear_strength: " << bond << "}\n";
  yaml << "  specimen: {outer_radius: 0.028, cavity_diameter: " << cavity << "}\n";
}

void fake_ucs_run(const fs::path& dir, double bond, double ucs) {
  fs::create_directories(dir);
  std::ofstream(dir / "stress_strain.csv") << "axial_strain,deviatoric_stress\n0,0\n0.01," << ucs << "\n0.02,"
                                           << 0.5 * ucs << "\n";
  const nlohmann::json s = {{"kind", "ucs"}, {"name", dir.filename().string()}, {"status", "ok"}, {"ucs", ucs},
                            {"peak_deviatoric_stress", ucs}, {"axial_strain_at_peak", 0.01},
                            {"confining_stress", 0.0}, {"bond_tensile_strength", bond}};
  std::ofstream(dir / "summary.json") << s.dump(2);
}

// The six bonded models of the study's Figs. 19/20 (B1-B3 x two cavities),
// with the stresses named in the test's rows below.
void fake_bonded_models(const fs::path& study) {
  fake_sand_run(study / "B1H8", 50, 0.008, 50e3, 100e3);
  fake_sand_run(study / "B2H8", 500, 0.008, 100e3, 300e3);
  fake_sand_run(study / "B3H8", 5000, 0.008, 200e3, -1);  // never catastrophic up to 400 kPa
  fake_sand_run(study / "B1H12", 50, 0.012, 25e3, 50e3);
  fake_sand_run(study / "B2H12", 500, 0.012, 50e3, 100e3);
  fake_sand_run(study / "UH8", 0, 0.008, 25e3, 50e3);
}

TEST(Orchestrator, ReportDrawsTheStudysFigs19And20WithTheUcsOfItsRuns) {
  if (!python_with_matplotlib()) GTEST_SKIP() << "/usr/bin/python3 with matplotlib and numpy is not installed";
  TempDir tmp;
  const fs::path study = tmp.path() / "twhc";
  fake_bonded_models(study);
  fake_sand_run(study / "B3H12", 5000, 0.012, 100e3, 200e3);
  fake_ucs_run(study / "UCS_B1", 50, 10e3);
  fake_ucs_run(study / "UCS_B2", 500, 40e3);
  fake_ucs_run(study / "UCS_B3", 5000, 80e3);
  const auto r = run(tmp.path(), "report " + quote(study.string()));
  ASSERT_TRUE(r.status.success()) << r.err << r.out;
  for (const char* png : {"sanding_fig19_catastrophic.png", "sanding_fig20_initiation.png"}) {
    EXPECT_NE(r.out.find((study / png).string()), std::string::npos) << r.out;
    EXPECT_EQ(slurp(study / png).substr(1, 3), "PNG") << png;
  }
  const std::string table = slurp(study / "sanding_strength.csv");
  EXPECT_EQ(table.rfind("run,bond_n,cavity_m,ucs_pa,ucs_source,normalised_ucs,initiation_pa,initiation_ratio,"
                        "catastrophic_pa,catastrophic_ratio,status,highest_stress_pa\n",
                        0),
            0u)
      << table;
  // Normalised by the 50 N run's UCS and, per cavity, its stresses.
  EXPECT_NE(table.find("\nB1H8,50,0.008,10000,run:UCS_B1,1,50000,1,100000,1,ok,400000\n"), std::string::npos) << table;
  EXPECT_NE(table.find("\nB2H8,500,0.008,40000,run:UCS_B2,4,100000,2,300000,3,ok,400000\n"), std::string::npos) << table;
  EXPECT_NE(table.find("\nB2H12,500,0.012,40000,run:UCS_B2,4,50000,2,100000,2,ok,400000\n"), std::string::npos) << table;
  EXPECT_NE(table.find("\nB3H12,5000,0.012,80000,run:UCS_B3,8,100000,4,200000,4,ok,400000\n"), std::string::npos)
      << table;
  // Never catastrophic: no ratio, and said so.
  EXPECT_NE(table.find("\nB3H8,5000,0.008,80000,run:UCS_B3,8,200000,4,,,ok,400000\n"), std::string::npos) << table;
  EXPECT_NE(r.err.find("B3H8: catastrophic stress not reached by 400 kPa"), std::string::npos) << r.err;
  // Unbonded: no UCS, not in the table, named on standard error.
  EXPECT_EQ(table.find("UH8"), std::string::npos) << table;
  EXPECT_NE(r.err.find("unbonded run(s) UH8: no UCS, left out of Figs. 19/20"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("UCS of 5000 N bonds: 80 kPa, from UCS_B3"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 7) << table;
}

TEST(Orchestrator, ReportFallsBackToTheStudysUcsAndLeavesUnreachedReferencesOut) {
  if (!python_with_matplotlib()) GTEST_SKIP() << "/usr/bin/python3 with matplotlib and numpy is not installed";
  TempDir tmp;
  const fs::path study = tmp.path() / "twhc";
  fake_bonded_models(study);
  // Stopped by an error after its 100 kPa stage, before any sanding.
  fake_sand_run(study / "B3H12", 5000, 0.012, -1, -1, 100e3, "failed");
  // A cavity whose weakest model never turned catastrophic: no ratio for it.
  fake_sand_run(study / "B1H16", 50, 0.016, 25e3, -1);
  fake_sand_run(study / "B2H16", 500, 0.016, 50e3, 200e3);
  const auto r = run(tmp.path(), "report " + quote(study.string()));
  ASSERT_TRUE(r.status.success()) << r.err << r.out;
  const std::string table = slurp(study / "sanding_strength.csv");
  // Table 3: 10.65, 47.29 and 87.79 kPa.
  EXPECT_NE(table.find("\nB2H8,500,0.008,47290,study,4.44038,100000,2,300000,3,ok,400000\n"), std::string::npos)
      << table;
  EXPECT_NE(table.find("\nB3H12,5000,0.012,87790,study,8.24319,,,,,failed,100000\n"), std::string::npos) << table;
  EXPECT_NE(table.find("\nB2H16,500,0.016,47290,study,4.44038,50000,2,200000,,ok,400000\n"), std::string::npos)
      << table;
  EXPECT_NE(r.err.find("UCS of 50 N bonds: 10.65 kPa, the study's (Table 3"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("B3H12: initiation stress not reached by 100 kPa (status failed"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(study / "sanding_fig20_initiation.png").substr(1, 3), "PNG");
}

TEST(Orchestrator, ReportOfAFolderWithoutRunsFailsWithOneLine) {
  if (!python_with_matplotlib()) GTEST_SKIP() << "/usr/bin/python3 with matplotlib and numpy is not installed";
  TempDir tmp;
  const fs::path empty = tmp.path() / "empty";
  fs::create_directories(empty / "sub");
  std::ofstream(empty / "sub" / "notes.txt") << "no run here\n";
  const auto r = run(tmp.path(), "report " + quote(empty.string()));
  EXPECT_EQ(r.status.code, 1);
  EXPECT_EQ(r.err, "plot_report: " + empty.string() +
                       ": neither a run folder (no summary.json) nor a folder of run folders (no subfolder holds "
                       "one)\n");
  EXPECT_TRUE(r.out.empty()) << r.out;
  const auto missing = run(tmp.path(), "report " + quote((tmp.path() / "nowhere").string()));
  EXPECT_EQ(missing.status.code, 1);
  EXPECT_EQ(std::count(missing.err.begin(), missing.err.end(), '\n'), 1) << missing.err;
}

TEST(Orchestrator, CommandLineErrors) {
  TempDir tmp;
  EXPECT_EQ(run(tmp.path(), "").status.code, 2);
  EXPECT_EQ(run(tmp.path(), "frobnicate").status.code, 2);
  const auto k = run(tmp.path(), "run " + ci_case() + " --set kind=sedimentation");
  EXPECT_EQ(k.status.code, 1);  // an invalid case: sedimentation.duration is required
  EXPECT_NE(k.err.find("sedimentation.duration"), std::string::npos) << k.err;
}

}  // namespace
}  // namespace bdl::orchestrator
