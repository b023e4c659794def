// Coupled runs with the real orchestrator, lbm_server and dem_adapter as
// three processes: the same run over ipc:// (children) and tcp://127.0.0.1
// (servers started apart, wildcard ports read back) gives identical digits,
// its VTK snapshots included; a permeability run leaves its grains and its
// steady flow in vtk/, the flow's mean velocity the one summary.json reports;
// a peer killed mid-run is named within the timeout, the rows written so far
// are kept and no process is left; a wrong endpoint and a foreign protocol
// version each give one line. The physics is the validation suite's
// (validation.sedimentation.*); the case here is the coarse sedimentation.
// A small sand production run stopped by SIGTERM and resumed from its
// checkpoint writes what the run never stopped writes, to the digit.
#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "bdl/orchestrator/child_process.hpp"
#include "bdl/protocol/transport.hpp"
#include "bdl/test/files.hpp"
#include "bdl/test/vtk.hpp"

namespace bdl::orchestrator {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

const std::string kOrchestrator = BDL_ORCHESTRATOR_EXE;
const std::string kLbmServer = BDL_LBM_SERVER_EXE;
const std::string kDemAdapter = BDL_DEM_ADAPTER_EXE;
const fs::path kSource = BDL_SOURCE_DIR;

using test::slurp;

class TempDir : public test::TempDir {
 public:
  TempDir() : test::TempDir("bdl-coupled-it") {}
};

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// The coarse sedimentation of the validation suite, shortened.
std::string coarse_case(double duration_s) {
  return quote((kSource / "cases/ci/sedimentation.yaml").string()) + " --set sedimentation.duration=" +
         std::to_string(duration_s);
}

ChildProcess start_orchestrator(const fs::path& cwd, const std::string& args) {
  SpawnOptions so;
  so.program = "/bin/sh";
  so.args = {"-c", "cd " + quote(cwd.string()) + " && exec " + quote(kOrchestrator) + " " + args + " >" +
                       quote((cwd / "stdout.txt").string()) + " 2>" + quote((cwd / "stderr.txt").string())};
  return ChildProcess::spawn(so);
}

// Processes whose command line contains `needle` (the shell of start() aside).
std::vector<pid_t> processes_mentioning(const std::string& needle) {
  std::vector<pid_t> out;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string cmd = slurp(e.path() / "cmdline");
    if (cmd.find(needle) != std::string::npos && cmd.find("/bin/sh") == std::string::npos)
      out.push_back(static_cast<pid_t>(std::stoi(name)));
  }
  return out;
}

nlohmann::json summary(const fs::path& dir) { return nlohmann::json::parse(slurp(dir / "summary.json")); }

std::size_t rows(const fs::path& csv) {
  const std::string t = slurp(csv);
  return static_cast<std::size_t>(std::count(t.begin(), t.end(), '\n'));
}

std::vector<std::string> pvd_files(const fs::path& pvd) { return test::pvd_files(slurp(pvd)); }
std::vector<double> vtk_array(const fs::path& file, const std::string& name) {
  return test::vtk_array(slurp(file), name);
}
// The name of the fluid snapshot at `count` (a decimal cycle or step), ten digits.
std::string fluid_file(const std::string& count) { return "fluid_" + std::string(10 - count.size(), '0') + count + ".vti"; }

// `orchestrator report DIR` succeeds and writes these plots into DIR.
void expect_report(const fs::path& cwd, const fs::path& dir, const std::vector<std::string>& plots) {
  auto report = start_orchestrator(cwd, "report " + quote(dir.string()));
  const auto st = report.wait_for(120s);
  ASSERT_TRUE(st && st->success()) << slurp(cwd / "stderr.txt");
  for (const auto& p : plots) {
    ASSERT_TRUE(fs::exists(dir / p)) << p << "\n" << slurp(cwd / "stderr.txt");
    EXPECT_GT(fs::file_size(dir / p), 10000u) << p;  // a drawn figure, not an empty canvas
  }
}

TEST(Coupled, IpcAndTcpGiveIdenticalTrajectoriesAndSnapshots) {
  TempDir tmp;
  const fs::path a = tmp.path() / "ipc", b = tmp.path() / "tcp";
  // Snapshots at cycle 0, every 40 cycles and at the end (DESIGN.md §6: every
  // run folder has its vtk/, the grain as a polygon and the fluid as image data).
  const std::string snapshots = " --set output.snapshot_every=40";
  auto ipc = start_orchestrator(tmp.path(), "run " + coarse_case(0.02) + snapshots + " --out " + quote(a.string()));
  const auto sa = ipc.wait_for(120s);
  ASSERT_TRUE(sa && sa->success()) << slurp(tmp.path() / "stderr.txt");

  auto lbm = spawn_tcp_server(kLbmServer, {}, (tmp.path() / "lbm_tcp.log").string());
  auto dem = spawn_tcp_server(kDemAdapter, {"--backend", "native"}, (tmp.path() / "dem_tcp.log").string());
  ASSERT_FALSE(lbm.endpoint.empty()) << slurp(tmp.path() / "lbm_tcp.log");
  ASSERT_FALSE(dem.endpoint.empty()) << slurp(tmp.path() / "dem_tcp.log");
  auto tcp = start_orchestrator(tmp.path(), "run " + coarse_case(0.02) + snapshots + " --out " + quote(b.string()) +
                                                 " --lbm " + lbm.endpoint + " --dem " + dem.endpoint);
  const auto sb = tcp.wait_for(120s);
  ASSERT_TRUE(sb && sb->success()) << slurp(tmp.path() / "stderr.txt");
  EXPECT_GT(rows(a / "trajectory.csv"), 10u);
  EXPECT_EQ(slurp(a / "trajectory.csv"), slurp(b / "trajectory.csv"));
  EXPECT_EQ(summary(a)["terminal_velocity"], summary(b)["terminal_velocity"]);
  const auto fluid = pvd_files(a / "vtk/fluid.pvd"), grains = pvd_files(a / "vtk/particles.pvd");
  ASSERT_GE(fluid.size(), 3u) << "cycle 0, at least one in between, the end";
  EXPECT_EQ(fluid.front(), "fluid_0000000000.vti");
  EXPECT_EQ(grains.front(), "particles_0000000000.vtp");
  const std::string last_row = [&] {
    std::istringstream csv(slurp(a / "timeseries.csv"));
    std::string line, last;
    while (std::getline(csv, line)) last = line;
    return last;
  }();
  const std::string end_cycle = last_row.substr(0, last_row.find(','));
  EXPECT_EQ(fluid.back(), fluid_file(end_cycle)) << last_row;
  EXPECT_EQ(grains.size(), fluid.size());
  EXPECT_EQ(vtk_array(a / "vtk" / grains.back(), "id").size(), 1u);
  // The grain covers a disc's worth of cells: pi d^2 / 4 over h^2 = 122.7.
  double covered = 0;
  for (double g : vtk_array(a / "vtk" / fluid.back(), "solid_fraction")) covered += g;
  EXPECT_NEAR(covered, std::numbers::pi * 2.5e-3 * 2.5e-3 / 4 / (2e-4 * 2e-4), 1e-3);
  for (const auto& f : fluid) EXPECT_EQ(slurp(a / "vtk" / f), slurp(b / "vtk" / f)) << f;
  for (const auto& f : grains) EXPECT_EQ(slurp(a / "vtk" / f), slurp(b / "vtk" / f)) << f;
  expect_report(tmp.path(), a, {"trajectory.png", "flow_field.png"});
  // Both external servers were told to shut down and ended by themselves.
  const auto el = lbm.process.wait_for(10s), ed = dem.process.wait_for(10s);
  ASSERT_TRUE(el && ed);
  EXPECT_TRUE(el->success() && ed->success());
}

// The suite's permeability case: the fixed grains once, the flow at the
// steady state whose superficial velocity summary.json reports.
TEST(Coupled, APermeabilityRunWritesItsGrainsAndItsSteadyFlow) {
  TempDir tmp;
  const fs::path out = tmp.path() / "perm";
  auto orch = start_orchestrator(tmp.path(), "run " + quote((kSource / "cases/ci/permeability.yaml").string()) +
                                                 " --out " + quote(out.string()));
  const auto st = orch.wait_for(300s);
  ASSERT_TRUE(st && st->success()) << slurp(tmp.path() / "stderr.txt");
  const auto s = summary(out);
  const auto grains = pvd_files(out / "vtk/particles.pvd"), fluid = pvd_files(out / "vtk/fluid.pvd");
  ASSERT_EQ(grains.size(), 1u);
  ASSERT_FALSE(fluid.empty());
  const std::string steps = std::to_string(s["steps"].get<long>());
  EXPECT_EQ(fluid.back(), fluid_file(steps));
  const auto ux = vtk_array(out / "vtk" / fluid.back(), "velocity");  // x, y, z per node
  const auto solid = vtk_array(out / "vtk" / fluid.back(), "solid_fraction");
  ASSERT_EQ(ux.size(), 3 * solid.size());
  ASSERT_FALSE(solid.empty());
  double q = 0, covered = 0;
  for (std::size_t k = 0; k < solid.size(); ++k) {
    q += ux[3 * k];
    covered += solid[k];
  }
  q /= static_cast<double>(solid.size());
  EXPECT_NEAR(q / s["superficial_velocity_m_s"].get<double>(), 1.0, 1e-9);
  EXPECT_NEAR(1 - covered / static_cast<double>(solid.size()), s["lattice_porosity"].get<double>(), 1e-9);
  expect_report(tmp.path(), out, {"permeability.png", "flow_field.png"});
}

// Kills `victim` (its socket names it) once the run has written rows, then
// expects the orchestrator to fail naming it, with rows kept and nothing left.
void kill_mid_run(const std::string& victim, const std::string& socket) {
  TempDir tmp;
  const fs::path out = tmp.path() / "run";
  auto orch = start_orchestrator(tmp.path(), "run " + coarse_case(5.0) + " --out " + quote(out.string()) +
                                                 " --timeout 6");
  for (int k = 0; k < 1000 && rows(out / "trajectory.csv") < 20; ++k) std::this_thread::sleep_for(10ms);
  ASSERT_GE(rows(out / "trajectory.csv"), 20u) << slurp(tmp.path() / "stderr.txt");
  const auto pids = processes_mentioning((out / socket).string());
  ASSERT_EQ(pids.size(), 1u) << victim;
  const auto killed_at = std::chrono::steady_clock::now();
  ::kill(pids[0], SIGKILL);
  const auto st = orch.wait_for(20s);
  ASSERT_TRUE(st.has_value()) << "the orchestrator did not end";
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - killed_at).count();
  EXPECT_LT(took, 6.0) << "longer than the request timeout";
  EXPECT_EQ(st->code, 1) << st->describe();
  const std::string err = slurp(tmp.path() / "stderr.txt");
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_NE(err.find(victim + " killed by signal SIGKILL"), std::string::npos) << err;
  const auto s = summary(out);
  EXPECT_EQ(s["status"], "failed");
  EXPECT_NE(s["error"].get<std::string>().find(victim), std::string::npos);
  // Every row written before the kill is still there, each line complete.
  const std::string traj = slurp(out / "trajectory.csv");
  EXPECT_GE(rows(out / "trajectory.csv"), 20u);
  EXPECT_EQ(traj.back(), '\n');
  EXPECT_TRUE(processes_mentioning(out.string()).empty());
  EXPECT_FALSE(fs::exists(out / "lbm.sock"));
  EXPECT_FALSE(fs::exists(out / "dem.sock"));
}

TEST(Coupled, KilledLbmServerIsNamed) { kill_mid_run("lbm_server", "lbm.sock"); }

// A hung (not dead) lbm_server: dem_adapter gives up on it first (half the
// request timeout per exchange) and the orchestrator's line names it.
TEST(Coupled, AHungLbmServerIsNamed) {
  TempDir tmp;
  const fs::path out = tmp.path() / "run";
  auto orch = start_orchestrator(tmp.path(), "run " + coarse_case(5.0) + " --out " + quote(out.string()) +
                                                 " --timeout 4");
  for (int k = 0; k < 1000 && rows(out / "trajectory.csv") < 20; ++k) std::this_thread::sleep_for(10ms);
  ASSERT_GE(rows(out / "trajectory.csv"), 20u) << slurp(tmp.path() / "stderr.txt");
  const auto pids = processes_mentioning((out / "lbm.sock").string());
  ASSERT_EQ(pids.size(), 1u);
  ::kill(pids[0], SIGSTOP);
  const auto st = orch.wait_for(20s);
  ::kill(pids[0], SIGCONT);  // in case it is still there
  ASSERT_TRUE(st.has_value()) << "the orchestrator did not end";
  EXPECT_EQ(st->code, 1) << st->describe();
  const std::string err = slurp(tmp.path() / "stderr.txt");
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_NE(err.find("lbm_server did not answer within 2000 ms"), std::string::npos) << err;
  EXPECT_EQ(summary(out)["status"], "failed");
  for (int k = 0; k < 200 && !processes_mentioning(out.string()).empty(); ++k) std::this_thread::sleep_for(10ms);
  EXPECT_TRUE(processes_mentioning(out.string()).empty());
}
TEST(Coupled, KilledDemAdapterIsNamed) { kill_mid_run("dem_adapter", "dem.sock"); }

TEST(Coupled, CtrlCStopsBothChildrenAndKeepsTheRows) {
  TempDir tmp;
  const fs::path out = tmp.path() / "run";
  auto orch = start_orchestrator(tmp.path(), "run " + coarse_case(5.0) + " --out " + quote(out.string()));
  for (int k = 0; k < 1000 && rows(out / "trajectory.csv") < 20; ++k) std::this_thread::sleep_for(10ms);
  ASSERT_GE(rows(out / "trajectory.csv"), 20u);
  orch.send_signal(SIGINT);
  const auto st = orch.wait_for(20s);
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->code, 128 + SIGINT) << st->describe();
  EXPECT_EQ(slurp(tmp.path() / "stderr.txt"), "orchestrator: error: interrupted by SIGINT\n");
  EXPECT_EQ(summary(out)["status"], "failed");
  EXPECT_GE(rows(out / "trajectory.csv"), 20u);
  EXPECT_TRUE(processes_mentioning(out.string()).empty());
  EXPECT_FALSE(fs::exists(out / "lbm.sock"));
  EXPECT_FALSE(fs::exists(out / "dem.sock"));
}

// Two runs in one folder would remove each other's sockets and outputs: the
// second is refused, and the first goes on.
TEST(Coupled, ASecondRunInTheSameFolderIsRefused) {
  TempDir tmp;
  const fs::path out = tmp.path() / "run";
  auto first = start_orchestrator(tmp.path(), "run " + coarse_case(5.0) + " --out " + quote(out.string()));
  for (int k = 0; k < 1000 && rows(out / "trajectory.csv") < 5; ++k) std::this_thread::sleep_for(10ms);
  ASSERT_GE(rows(out / "trajectory.csv"), 5u);
  const fs::path second_dir = tmp.path() / "second";
  fs::create_directories(second_dir);
  auto second = start_orchestrator(second_dir, "run " + coarse_case(0.01) + " --out " + quote(out.string()));
  const auto st2 = second.wait_for(30s);
  ASSERT_TRUE(st2.has_value());
  EXPECT_EQ(st2->code, 1);
  const std::string err = slurp(second_dir / "stderr.txt");
  EXPECT_EQ(err.rfind("orchestrator: error: another orchestrator run (pid ", 0), 0u) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  const std::size_t before = rows(out / "trajectory.csv");
  std::this_thread::sleep_for(300ms);
  EXPECT_GT(rows(out / "trajectory.csv"), before) << "the first run stopped";
  first.send_signal(SIGINT);
  ASSERT_TRUE(first.wait_for(20s).has_value());
}

TEST(Coupled, AWrongEndpointGivesOneLine) {
  TempDir tmp;
  const fs::path out = tmp.path() / "run";
  // Nothing listens on this socket.
  auto orch = start_orchestrator(tmp.path(), "run " + coarse_case(0.01) + " --out " + quote(out.string()) +
                                                 " --lbm ipc://" + (tmp.path() / "nobody.sock").string());
  const auto st = orch.wait_for(60s);
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->code, 1);
  const std::string err = slurp(tmp.path() / "stderr.txt");
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_NE(err.find("lbm_server did not answer Hello"), std::string::npos) << err;
  EXPECT_NE(err.find("nobody.sock"), std::string::npos) << err;
}

// A dem_adapter started by someone else must serve the case's backend.
TEST(Coupled, AnAdapterOfAnotherBackendGivesOneLine) {
  TempDir tmp;
  auto lbm = spawn_tcp_server(kLbmServer, {}, (tmp.path() / "lbm_tcp.log").string());
  auto dem = spawn_tcp_server(kDemAdapter, {"--backend", "native"}, (tmp.path() / "dem_tcp.log").string());
  ASSERT_FALSE(lbm.endpoint.empty() || dem.endpoint.empty());
  const fs::path out = tmp.path() / "run";
  auto orch = start_orchestrator(tmp.path(), "run " + coarse_case(0.01) + " --out " + quote(out.string()) + " --lbm " +
                                                 lbm.endpoint + " --dem " + dem.endpoint +
                                                 " --set dem.backend=liggghts --set dem.liggghts.script=" +
                                                 std::string(BDL_SOURCE_DIR) + "/cases/liggghts/monolayer_2d.in");
  const auto st = orch.wait_for(60s);
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->code, 1);
  const std::string err = slurp(tmp.path() / "stderr.txt");
  EXPECT_EQ(err, "orchestrator: error: dem_adapter at " + dem.endpoint +
                     " serves the native backend; the case asks for dem.backend liggghts\n");
  // The folder keeps the script the run read (case.yaml names only its path),
  // failed run or not.
  EXPECT_EQ(slurp(out / "liggghts.in"), slurp(fs::path(BDL_SOURCE_DIR) / "cases/liggghts/monolayer_2d.in"));
  lbm.process.send_signal(SIGTERM);
  dem.process.send_signal(SIGTERM);
  EXPECT_TRUE(lbm.process.wait_for(10s).has_value());
  EXPECT_TRUE(dem.process.wait_for(10s).has_value());
}

TEST(Coupled, AForeignProtocolVersionGivesOneLine) {
  TempDir tmp;
  // A stand-in lbm_server that answers Hello with another version.
  protocol::Context ctx;
  protocol::Server fake(ctx, "tcp://127.0.0.1:*", {.name = "fake"});
  std::thread t([&] {
    fake.serve([](const v1::Request&, v1::Reply& rep) {
      auto* h = rep.mutable_hello();
      h->set_protocol_version(protocol::kProtocolVersion + 1);
      h->set_role(v1::ROLE_LBM_SERVER);
      return true;
    });
  });
  const fs::path out = tmp.path() / "run";
  auto orch = start_orchestrator(tmp.path(), "run " + coarse_case(0.01) + " --out " + quote(out.string()) +
                                                 " --lbm " + fake.endpoint());
  const auto st = orch.wait_for(60s);
  fake.stop();
  t.join();
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->code, 1);
  const std::string err = slurp(tmp.path() / "stderr.txt");
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_NE(err.find("protocol version " + std::to_string(protocol::kProtocolVersion + 1)), std::string::npos)
      << err;
  EXPECT_TRUE(processes_mentioning(out.string()).empty());
}

// A ring of 200 grains, three short stress levels: about 10 s in all.
std::string small_ring_case() {
  return quote((kSource / "cases/ci/sand_production.yaml").string()) +
         " --set schedule.cycles_per_stage=6000 --set 'schedule.confining_stress=[50e3, 100e3, 150e3]'"
         " --set dem.particles.count=200 --set dem.specimen.outer_radius=0.02"
         " --set dem.specimen.cavity_diameter=0.006";
}

// The first line where two files differ ("" when they are the same).
std::string first_difference(const fs::path& a, const fs::path& b) {
  std::istringstream x(slurp(a)), y(slurp(b));
  std::string lx, ly;
  for (int line = 1;; ++line) {
    const bool gx = static_cast<bool>(std::getline(x, lx)), gy = static_cast<bool>(std::getline(y, ly));
    if (!gx && !gy) return "";
    if (gx != gy || lx != ly)
      return a.filename().string() + " line " + std::to_string(line) + ": '" + (gx ? lx : "(end)") + "' against '" +
             (gy ? ly : "(end)") + "'";
  }
}

int finish(ChildProcess& orch) {
  const auto st = orch.wait_for(180s);
  if (!st) {
    orch.send_signal(SIGKILL);
    return -1;
  }
  return st->code;
}

// Starts the orchestrator with `args` in `cwd` and stops it with `signal` 300 ms
// after the run in `folder` has written a checkpoint with `stages` stages and
// then `segments` segments done, before its end (`whole_rows`: the rows of
// the run never stopped). While it runs, summary.json holds its completed
// stages, as a run killed without warning would leave it. SIGTERM ends the
// run as failed; after SIGKILL the summary still says running, and both
// servers, told by the kernel that their parent is gone, end by themselves.
void stop_after(const fs::path& cwd, const fs::path& folder, const std::string& args, int stages, int segments,
                std::size_t whole_rows, int signal = SIGTERM) {
  auto orch = start_orchestrator(cwd, args);
  const auto written = [&] {
    const auto j = nlohmann::json::parse(slurp(folder / "checkpoint" / "run.json"), nullptr, false);
    if (!j.is_object()) return false;
    const int done = j.value("next_stage", 0), part = j.value("next_segment", 0);
    return done > stages || (done == stages && part >= segments);
  };
  for (int k = 0; k < 6000 && !written(); ++k) std::this_thread::sleep_for(20ms);
  ASSERT_TRUE(written()) << args << ": " << slurp(cwd / "stderr.txt");
  std::this_thread::sleep_for(300ms);
  const auto mid = summary(folder);
  EXPECT_EQ(mid["status"], "running");
  EXPECT_GE(mid["stages"].size(), static_cast<std::size_t>(stages));
  orch.send_signal(signal);
  if (signal == SIGKILL) {
    const auto st = orch.wait_for(30s);
    ASSERT_TRUE(st.has_value());
    EXPECT_EQ(st->signal, SIGKILL) << st->describe();
    EXPECT_EQ(summary(folder)["status"], "running");
    const auto killed = std::chrono::steady_clock::now();
    for (int k = 0; k < 500 && !processes_mentioning(folder.string()).empty(); ++k) std::this_thread::sleep_for(20ms);
    std::cout << "[ measured ] servers gone "
              << std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count()
              << " s after the orchestrator's SIGKILL\n";
    std::string left;
    for (pid_t p : processes_mentioning(folder.string())) left += " " + slurp("/proc/" + std::to_string(p) + "/status").substr(0, 120);
    ASSERT_TRUE(processes_mentioning(folder.string()).empty()) << "a server outlived the killed orchestrator:" << left;
  } else {
    ASSERT_EQ(finish(orch), 128 + SIGTERM) << slurp(cwd / "stderr.txt");
    EXPECT_EQ(summary(folder)["status"], "failed");
  }
  ASSERT_LT(rows(folder / "timeseries.csv"), whole_rows) << "the run was not cut short";
}

// sand_production.hpp, "Checkpoints": stopped in its second stage after a
// checkpoint within it (SIGTERM, as a batch queue's time limit sends), resumed,
// killed in its third after the checkpoint at a stage's end (SIGKILL, as the
// kernel's out-of-memory killer or a lost node leaves it: no last word), and
// resumed again, the run writes timeseries.csv, events.csv and the summary's
// stages as the run that was never stopped did, byte for byte; while it runs,
// summary.json holds its completed stages. Rows every
// 3000 cycles against segments of 2000 put the stress ramp of a stage across
// its first checkpoint;
// the logs of the earlier sessions are kept. A finished run, a folder without a run, a
// changed case and an override of anything but the threads are refused with
// one line.
TEST(Coupled, AResumedSandProductionRunIsTheRunNeverStopped) {
  TempDir tmp;
  const fs::path whole = tmp.path() / "whole", cut = tmp.path() / "cut";
  const std::string ring = small_ring_case() + " --set output.every=3000";
  {
    auto orch = start_orchestrator(tmp.path(), "run " + ring + " --out " + quote(whole.string()));
    ASSERT_EQ(finish(orch), 0) << slurp(tmp.path() / "stderr.txt");
  }
  ASSERT_EQ(summary(whole)["stages"].size(), 3u);
  // Each row's max_mach is the largest over the exchanges since the row
  // before, so the rows together hold the run's largest.
  {
    std::istringstream csv(slurp(whole / "timeseries.csv"));
    std::string line, cell;
    std::getline(csv, line);
    std::size_t column = 0;
    for (std::istringstream head(line); std::getline(head, cell, ',') && cell != "max_mach";) ++column;
    double largest = 0;
    while (std::getline(csv, line)) {
      std::istringstream row(line);
      for (std::size_t k = 0; k <= column; ++k) std::getline(row, cell, ',');
      if (!cell.empty()) largest = std::max(largest, std::stod(cell));
    }
    EXPECT_GT(largest, 0.0);
    EXPECT_DOUBLE_EQ(largest, summary(whole)["numerics"]["max_mach"].get<double>());
  }
  // Stopped in its second level; resumed and killed (SIGKILL) in its third (the
  // resumed session's own checkpoint); resumed to the end.
  ASSERT_NO_FATAL_FAILURE(stop_after(tmp.path(), cut, "run " + ring + " --out " + quote(cut.string()), 1, 1,
                                     rows(whole / "timeseries.csv")));
  ASSERT_NO_FATAL_FAILURE(stop_after(tmp.path(), cut, "resume " + quote(cut.string()) + " --set dem.threads=2", 2, 0,
                                     rows(whole / "timeseries.csv"), SIGKILL));
  {
    auto orch = start_orchestrator(tmp.path(), "resume " + quote(cut.string()));
    ASSERT_EQ(finish(orch), 0) << slurp(tmp.path() / "stderr.txt");
  }
  EXPECT_EQ(first_difference(whole / "timeseries.csv", cut / "timeseries.csv"), "");
  EXPECT_EQ(first_difference(whole / "events.csv", cut / "events.csv"), "");
  const auto a = summary(whole), b = summary(cut);
  EXPECT_EQ(b["status"], "ok");
  for (const char* key : {"stages", "produced_total", "grains_remaining", "initiation_stress", "catastrophic_stress",
                          "cycles", "steps", "numerics", "checkpoint"})
    EXPECT_EQ(a[key], b[key]) << key;
  ASSERT_EQ(b["resumed"].size(), 2u);
  EXPECT_EQ(b["resumed"][0]["after_stage"].get<int>(), 1);
  EXPECT_GE(b["resumed"][0]["segments_done"].get<int>(), 1) << "the first resume was not within a stage";
  EXPECT_EQ(b["resumed"][1]["after_stage"].get<int>(), 2);
  EXPECT_TRUE(fs::exists(cut / "dem_adapter.1.log"));
  EXPECT_TRUE(fs::exists(cut / "dem_adapter.2.log"));
  EXPECT_TRUE(processes_mentioning(cut.string()).empty());

  const auto refused = [&](const std::string& args, const std::string& says) {
    auto orch = start_orchestrator(tmp.path(), args);
    EXPECT_EQ(finish(orch), 1) << args;
    const std::string err = slurp(tmp.path() / "stderr.txt");
    EXPECT_NE(err.find(says), std::string::npos) << args << ": " << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << args << ": " << err;
  };
  refused("resume " + quote(whole.string()), "has finished");
  refused("resume " + quote(tmp.path().string()), "holds no case.yaml");
  refused("resume " + quote(cut.string()) + " --set lbm.tau=0.6", "only dem.threads and lbm.threads");
  // The case in the folder edited after the checkpoint.
  fs::copy(cut, tmp.path() / "edited", fs::copy_options::recursive);
  {
    std::string text = slurp(tmp.path() / "edited" / "case.yaml");
    const auto at = text.find("cycles_per_stage: 6000");
    ASSERT_NE(at, std::string::npos) << text;
    text.replace(at, 22, "cycles_per_stage: 7000");
    std::ofstream(tmp.path() / "edited" / "case.yaml") << text;
    std::ofstream(tmp.path() / "edited" / "summary.json") << "{\"status\": \"failed\"}\n";
  }
  refused("resume " + quote((tmp.path() / "edited").string()), "is not the case the checkpoint was written for");
  // A run the lattice failed after its last checkpoint: resumed by the build
  // that failed (its summary's versions.build), it would fail there again, so
  // it is refused; another build, or one of an edited tree ("-dirty"), may
  // differ and goes on.
  const fs::path lattice = tmp.path() / "lattice";
  fs::copy(cut, lattice, fs::copy_options::recursive);
  const auto failed_by = [&](const std::string& build) {
    nlohmann::json s = {{"status", "failed"},
                        {"versions", {{"build", build}}},
                        {"interrupted_stage", {{"cause", "lattice"}, {"ended_by", "the Mach number reached 0.31"}}}};
    std::ofstream(lattice / "summary.json") << s.dump(1) << '\n';
  };
  const std::string this_build = b["versions"]["build"].get<std::string>();
  failed_by(this_build);
  if (!this_build.ends_with("-dirty")) {
    refused("resume " + quote(lattice.string()), "the Mach number reached 0.31");
    failed_by("0123456789ab");
  }
  // Here it goes on through `sweep --skip-done`, which resumes an unfinished
  // run of the same case (at other thread counts) and keeps its run.log.
  std::ofstream(lattice / "run.log") << "the session that failed\n";
  const auto from = nlohmann::json::parse(slurp(lattice / "checkpoint" / "run.json"));
  {
    auto orch = start_orchestrator(tmp.path(), "sweep " + ring + " --set output.dir=" + quote(lattice.string()) +
                                                   " --set lbm.threads=2 --skip-done");
    ASSERT_EQ(finish(orch), 0) << slurp(tmp.path() / "stderr.txt");
  }
  EXPECT_NE(slurp(tmp.path() / "stdout.txt").find("resumes from"), std::string::npos) << slurp(tmp.path() / "stdout.txt");
  EXPECT_EQ(slurp(lattice / "run.1.log"), "the session that failed\n");
  const auto resumed = summary(lattice);
  EXPECT_EQ(resumed["status"], "ok");
  ASSERT_FALSE(resumed["resumed"].empty());
  EXPECT_EQ(resumed["resumed"].back()["cycle"], from["cycle"]);
  EXPECT_EQ(first_difference(whole / "timeseries.csv", lattice / "timeseries.csv"), "");
}

// The largest fluid mass drift of a stage (stages[].fluid_mass_drift) is kept
// over its segments: a run stopped after the first segment of a stage, whose
// drift is the stage's largest (the outer pressure falling from 3 kPa to 0 in
// the second), and resumed gives the stage the drift of the run never stopped.
// Rows every 500 cycles measure the drift in each segment's second half.
TEST(Coupled, AResumedRunKeepsTheDriftOfTheStageInProgress) {
  TempDir tmp;
  const fs::path whole = tmp.path() / "whole", cut = tmp.path() / "cut";
  const std::string ring = small_ring_case() +
                           " --set output.every=500 --set 'schedule.confining_stress=[50e3, 100e3]'"
                           " --set 'schedule.pressure_ramp=[3000, 3000]'";
  {
    auto orch = start_orchestrator(tmp.path(), "run " + ring + " --out " + quote(whole.string()));
    ASSERT_EQ(finish(orch), 0) << slurp(tmp.path() / "stderr.txt");
  }
  const auto a = summary(whole);
  ASSERT_EQ(a["stages"].size(), 2u);
  ASSERT_TRUE(a["stages"][1]["fluid_mass_drift"].is_number()) << a["stages"][1];
  ASSERT_NO_FATAL_FAILURE(stop_after(tmp.path(), cut, "run " + ring + " --out " + quote(cut.string()), 1, 1,
                                     rows(whole / "timeseries.csv")));
  const auto ck = nlohmann::json::parse(slurp(cut / "checkpoint" / "run.json"));
  ASSERT_EQ(ck["next_stage"], 1);
  ASSERT_EQ(ck["next_segment"], 1);
  // The premise: the stage's drift is its first segment's, in the checkpoint.
  ASSERT_EQ(ck["stage_in_progress"]["mass_drift"], a["stages"][1]["fluid_mass_drift"]);
  {
    auto orch = start_orchestrator(tmp.path(), "resume " + quote(cut.string()));
    ASSERT_EQ(finish(orch), 0) << slurp(tmp.path() / "stderr.txt");
  }
  const auto b = summary(cut);
  EXPECT_EQ(b["stages"], a["stages"]);
  EXPECT_EQ(first_difference(whole / "timeseries.csv", cut / "timeseries.csv"), "");
}

// dem.specimen.boundary_speed_limit end to end: the run logs the limit,
// records it in summary.specimen, and counts per stage the grain-cycles in
// which it left a boundary grain unloaded (stages[].boundary_unloaded_grain_cycles);
// the count of a stage cut by a stop is carried over the resume. A limit of
// 5 cm/s acts while the stress ramps up at each level (thousands of
// grain-cycles), yet the ring still carries its load: a grain its own
// contacts throw back once unloaded (about F / sqrt(k m), 5 cm/s here at 50
// kPa) is braked by its load, not unloaded. When the limit also unloaded
// those, the first stage relaxed by 0.90 (0.03 and 0.05 without a limit).
TEST(Coupled, TheBoundarySpeedLimitIsCountedPerStageOverAResume) {
  TempDir tmp;
  const fs::path whole = tmp.path() / "whole", cut = tmp.path() / "cut", free = tmp.path() / "free";
  const std::string ring = small_ring_case() +
                           " --set output.every=1000 --set 'schedule.confining_stress=[50e3, 100e3]'";
  const std::string limited = ring + " --set dem.specimen.boundary_speed_limit=0.05";
  {
    auto orch = start_orchestrator(tmp.path(), "run " + limited + " --out " + quote(whole.string()));
    ASSERT_EQ(finish(orch), 0) << slurp(tmp.path() / "stderr.txt");
  }
  const std::string log = slurp(tmp.path() / "stdout.txt");
  EXPECT_NE(log.find("boundary speed limit 0.05 m/s"), std::string::npos) << log;
  EXPECT_NE(log.find("stage 2: the boundary speed limit left a boundary grain unloaded in"), std::string::npos);
  const auto a = summary(whole);
  ASSERT_EQ(a["stages"].size(), 2u);
  EXPECT_EQ(a["specimen"]["boundary_speed_limit_m_s"].get<double>(), 0.05);
  std::uint64_t unloaded = 0;
  for (const auto& st : a["stages"]) {
    unloaded += st.at("boundary_unloaded_grain_cycles").get<std::uint64_t>();
    EXPECT_LT(st.at("stress_relaxation").get<double>(), 0.2) << st;
  }
  std::cout << "[ measured ] grain-cycles unloaded by the limit: " << a["stages"][0]["boundary_unloaded_grain_cycles"]
            << " and " << a["stages"][1]["boundary_unloaded_grain_cycles"] << ", relaxation "
            << a["stages"][0]["stress_relaxation"] << " and " << a["stages"][1]["stress_relaxation"] << "\n";
  EXPECT_GT(unloaded, 0u);
  ASSERT_NO_FATAL_FAILURE(stop_after(tmp.path(), cut, "run " + limited + " --out " + quote(cut.string()), 1, 1,
                                     rows(whole / "timeseries.csv")));
  {
    auto orch = start_orchestrator(tmp.path(), "resume " + quote(cut.string()));
    ASSERT_EQ(finish(orch), 0) << slurp(tmp.path() / "stderr.txt");
  }
  EXPECT_EQ(summary(cut)["stages"], a["stages"]);
  // Without the limit there is no count.
  {
    auto orch = start_orchestrator(tmp.path(), "run " + ring + " --set 'schedule.confining_stress=[50e3]' --out " +
                                                   quote(free.string()));
    ASSERT_EQ(finish(orch), 0) << slurp(tmp.path() / "stderr.txt");
  }
  const auto f = summary(free);
  EXPECT_FALSE(f["stages"][0].contains("boundary_unloaded_grain_cycles"));
  EXPECT_TRUE(f["specimen"]["boundary_speed_limit_m_s"].is_null());
}

// timeseries.csv's rows by their cycle (the first column), without max_mach:
// the largest since the row before, which a finer series reads over less.
std::map<std::string, std::string> rows_by_cycle(const fs::path& csv) {
  const auto fields = [](const std::string& line) {
    std::vector<std::string> f;
    std::istringstream in(line);
    for (std::string x; std::getline(in, x, ',');) f.push_back(x);
    return f;
  };
  std::map<std::string, std::string> out;
  std::istringstream in(slurp(csv));
  std::string line;
  std::getline(in, line);
  const auto header = fields(line);
  const auto mach = std::find(header.begin(), header.end(), "max_mach") - header.begin();
  EXPECT_LT(static_cast<std::size_t>(mach), header.size()) << line;
  while (std::getline(in, line)) {
    auto f = fields(line);
    if (static_cast<std::size_t>(mach) < f.size()) f[static_cast<std::size_t>(mach)].clear();
    std::string row;
    for (const auto& x : f) row += x + ",";
    out[f.at(0)] = row;
  }
  return out;
}

// schedule.ramp_cycles pins the stress and pressure ramps: with it, a time
// series twice as fine is the same trajectory, row for row where both have
// one (max_mach aside); without it the ramps follow output.every, and the
// rows part. (Both intervals are at least the 500-cycle erosion interval,
// which then sets the requests; orchestrator/README.md.)
TEST(Coupled, RampCyclesMakeTheTrajectoryIndependentOfTheRowInterval) {
  TempDir tmp;
  const std::string ring = small_ring_case() + " --set 'schedule.confining_stress=[50e3]'";
  const fs::path coarse = tmp.path() / "coarse", pinned = tmp.path() / "pinned", loose = tmp.path() / "loose";
  for (const auto& [dir, extra] : {std::pair{coarse, std::string(" --set output.every=2000")},
                                   std::pair{pinned, std::string(" --set output.every=1000 --set schedule.ramp_cycles=2000")},
                                   std::pair{loose, std::string(" --set output.every=1000")}}) {
    auto orch = start_orchestrator(tmp.path(), "run " + ring + extra + " --out " + quote(dir.string()));
    ASSERT_EQ(finish(orch), 0) << slurp(tmp.path() / "stderr.txt");
  }
  const auto a = rows_by_cycle(coarse / "timeseries.csv"), b = rows_by_cycle(pinned / "timeseries.csv"),
             c = rows_by_cycle(loose / "timeseries.csv");
  ASSERT_GE(a.size(), 3u);
  EXPECT_GT(b.size(), a.size());
  std::size_t common = 0, parted = 0;
  for (const auto& [cycle, row] : a) {
    if (const auto it = b.find(cycle); it != b.end()) {
      ++common;
      EXPECT_EQ(it->second, row) << "cycle " << cycle;
    }
    if (const auto it = c.find(cycle); it != c.end() && it->second != row) ++parted;
  }
  EXPECT_EQ(common, a.size());
  EXPECT_GT(parted, 0u) << "without ramp_cycles the finer rows should have shortened the ramps";
  EXPECT_EQ(summary(pinned)["stages"][0]["produced"], summary(coarse)["stages"][0]["produced"]);
}

}  // namespace
}  // namespace bdl::orchestrator
