// orchestrator run: load the case, prepare the run folder, start the server,
// run the kind, write the summary (also when it fails).
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>

#include "bdl/orchestrator/biaxial.hpp"
#include "bdl/orchestrator/case.hpp"
#include "bdl/orchestrator/child_process.hpp"
#include "bdl/orchestrator/commands.hpp"
#include "bdl/orchestrator/dem_link.hpp"
#include "bdl/orchestrator/lbm_link.hpp"
#include "bdl/orchestrator/permeability.hpp"
#include "bdl/orchestrator/poiseuille.hpp"
#include "bdl/orchestrator/progress.hpp"
#include "bdl/orchestrator/recording.hpp"
#include "bdl/orchestrator/sand_production.hpp"
#include "bdl/orchestrator/sedimentation.hpp"
#include "bdl/orchestrator/signals.hpp"
#include "bdl/protocol/transport.hpp"
#include "bdl_build_id.hpp"
#include "cli_util.hpp"

namespace bdl::orchestrator {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

const char* version() { return BDL_VERSION_STRING; }
const char* build_id() { return BDL_BUILD_ID; }

namespace {

std::string lbm_server_program(const RunOptions& o) {
  if (!o.lbm_server_program.empty()) return o.lbm_server_program;
  if (const char* env = std::getenv("BDL_LBM_SERVER"); env && *env) return env;
  return (fs::path(self_executable()).parent_path() / "lbm_server").string();
}

std::string dem_adapter_program(const RunOptions& o) {
  if (!o.dem_adapter_program.empty()) return o.dem_adapter_program;
  if (const char* env = std::getenv("BDL_DEM_ADAPTER"); env && *env) return env;
  return (fs::path(self_executable()).parent_path() / "dem_adapter").string();
}

bool uses_dem_only(Kind k) { return k == Kind::biaxial || k == Kind::ucs; }
bool is_coupled(Kind k) {
  return k == Kind::sedimentation || k == Kind::permeability || k == Kind::sand_production;
}

}  // namespace

bool reads_liggghts_script(const Case& c) {
  return (uses_dem_only(c.kind) || is_coupled(c.kind)) && c.dem.backend == DemBackend::liggghts && c.dem.liggghts;
}

namespace {

json versions(const std::string& server_version, const std::string& dem_version) {
  json v;
  v["bdl"] = version();
  v["build"] = build_id();
  v["protocol"] = protocol::kProtocolVersion;
  if (!server_version.empty()) v["lbm_server"] = server_version;
  if (!dem_version.empty()) v["dem_adapter"] = dem_version;
  return v;
}

}  // namespace

namespace {

// What a run that the lattice failed records, when resuming it would meet the
// same failure: the resumed run is the run never stopped, to the digit, as
// long as this build is the one that failed (its summary's versions.build) and
// not a working tree since edited. The checkpoint's build does not decide it:
// a run resumed by a newer build and failed there carries the older one's.
std::optional<std::string> repeated_failure(const RunFolder& folder) {
  const auto text = read_file(folder.path("summary.json"));
  const json s = text ? json::parse(*text, nullptr, /*allow_exceptions=*/false) : json();
  if (!s.is_object() || !s.contains("interrupted_stage") || !s["interrupted_stage"].is_object()) return {};
  const json& stage = s["interrupted_stage"];
  if (stage.value("cause", "") != "lattice") return {};
  const std::string failed_by =
      s.contains("versions") && s["versions"].is_object() ? s["versions"].value("build", std::string()) : std::string();
  const std::string build = build_id();
  if (failed_by != build || build.ends_with("-dirty")) return {};
  return stage.value("ended_by", std::string("the lattice failed"));
}

}  // namespace

int run_command(const RunOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  if (o.resume) {
    for (const auto& s : o.overrides) {
      if (s.rfind("dem.threads=", 0) != 0 && s.rfind("lbm.threads=", 0) != 0)
        return error_line("resume: --set " + s + ": only dem.threads and lbm.threads may change in a resumed run");
    }
    std::error_code ec;
    if (!fs::exists(o.case_path, ec))
      return error_line("resume: " + o.out_dir + " holds no case.yaml: it is not a run folder");
    // A finished run has nothing left to run (its last checkpoint is a stage before its end).
    if (const auto text = read_file((fs::path(o.out_dir) / "summary.json").string())) {
      const json s = json::parse(*text, nullptr, /*allow_exceptions=*/false);
      if (s.is_object() && s.value("status", "") == "ok")
        return error_line("resume: the run in " + o.out_dir + " has finished (status ok in its summary.json)");
    }
  }
  auto loaded = try_load_case(o.case_path, o.overrides);
  if (!loaded.ok()) {
    for (const auto& d : loaded.diagnostics) std::cerr << d.to_string() << '\n';
    return 1;
  }
  Case c = std::move(*loaded.value);
  if (!o.out_dir.empty()) c.output.dir = o.out_dir;
  if (o.resume && c.kind != Kind::sand_production)
    return error_line("resume: " + o.out_dir + " holds a " + std::string(to_string(c.kind)) +
                      " run; only sand_production runs write checkpoints");
  if (o.resume && c.dem.backend != DemBackend::native)
    return error_line("resume: the " + std::string(to_string(c.dem.backend)) +
                      " backend cannot read checkpoints (native only)");
  if (c.kind != Kind::poiseuille && !uses_dem_only(c.kind) && !is_coupled(c.kind)) {
    return error_line("kind '" + std::string(to_string(c.kind)) + "' is not available in this version");
  }
  std::optional<LiggghtsInput> liggghts;
  if (reads_liggghts_script(c)) {
    liggghts.emplace();
    liggghts->script_name = c.dem.liggghts->script;
    auto text = read_file(liggghts->script_name);
    if (!text) return error_line("dem.liggghts.script: cannot read '" + liggghts->script_name + "'");
    liggghts->script = std::move(*text);
  }
  if (c.kind == Kind::poiseuille && !o.dem_endpoint.empty()) {
    spdlog::warn("--dem {} is not used: kind {} has no particles", o.dem_endpoint, to_string(c.kind));
  }
  if (uses_dem_only(c.kind) && !o.lbm_endpoint.empty()) {
    spdlog::warn("--lbm {} is not used: kind {} has no fluid", o.lbm_endpoint, to_string(c.kind));
  }

  std::optional<RunFolder> folder;
  try {
    folder.emplace(output_dir_of(c));
    folder->claim();
    if (o.resume) {
      const auto ck = checkpoint_dir(*folder);
      if (!ck)
        throw std::runtime_error("resume: no checkpoint in " + folder->dir() +
                                 " (a sand_production run writes one after every constant-pressure segment)");
      if (const auto failed = repeated_failure(*folder))
        throw std::runtime_error("resume: the run in " + folder->dir() + " failed after its last checkpoint (" +
                                 *failed + "), and this build resumes it to the digit into the same failure: "
                                 "change the case and run it again");
      // Sockets a killed run left behind would stop the servers binding.
      std::error_code ec;
      for (const char* sock : {"lbm.sock", "dem.sock"}) fs::remove(folder->path(sock), ec);
      for (const char* name : {"lbm_server", "dem_adapter"}) folder->keep_previous_log(name);
    } else {
      folder->remove_previous_outputs();
      std::vector<std::string> header{"bdl " + std::string(version()) + ": the case as run, from " + o.case_path +
                                      " (defaults filled in, overrides applied)"};
      for (const auto& s : o.overrides) header.push_back("--set " + s);
      folder->write_file("case.yaml", emit_case_yaml(c, header));
      if (liggghts) folder->write_file(kLiggghtsScriptCopy, liggghts->script);
    }
  } catch (const std::exception& e) {
    return error_line(e.what());
  }
  spdlog::info("{} (kind {}): {} in {}", c.name, to_string(c.kind), o.resume ? "resuming the run" : "output",
               folder->dir());

  json summary;
  summary["kind"] = std::string(to_string(c.kind));
  summary["name"] = c.name;
  summary["status"] = "running";
  summary["error"] = nullptr;
  summary["steps"] = 0;
  summary["wall_time_s"] = nullptr;

  std::string server_version, dem_version;
  const auto write_summary = [&](const char* status, const std::string& error) {
    summary["status"] = status;
    if (error.empty()) {
      summary.erase("error");
    } else {
      summary["error"] = error;
    }
    summary["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    summary["versions"] = versions(server_version, dem_version);
    folder->write_file("summary.json", summary.dump(2) + "\n");
  };
  const auto write_failed = [&](const std::string& error) {
    try {
      write_summary("failed", error);
    } catch (const std::exception& w) {
      spdlog::warn("could not write summary.json: {}", w.what());
    }
  };

  SignalScope signals;
  // Runs one kind's body; every failure leaves a failed summary.json and one
  // line on stderr. On an exception the link's destructor has already killed
  // a child server and removed its socket.
  const auto guarded = [&](const std::function<void()>& body) -> int {
    try {
      body();
      write_summary("ok", "");
      spdlog::info("done: results in {}", folder->dir());
      return 0;
    } catch (const Interrupted& e) {
      write_failed(e.what());
      error_line(e.what());
      return 128 + e.signal();
    } catch (const std::exception& e) {
      write_failed(e.what());
      return error_line(e.what());
    }
  };
  const auto dem_options = [&] {
    DemLinkOptions dlo;
    dlo.endpoint = o.dem_endpoint;
    dlo.run_dir = folder->dir();
    dlo.request_timeout = o.request_timeout;
    dlo.backend = std::string(to_string(c.dem.backend));
    if (liggghts) {
      dlo.liggghts = liggghts;
      dlo.liggghts->log_path = (std::filesystem::absolute(folder->dir()) / "liggghts.log").string();
    }
    if (dlo.endpoint.empty()) dlo.adapter_program = dem_adapter_program(o);
    return dlo;
  };
  const auto lbm_options = [&] {
    LbmLinkOptions lo;
    lo.endpoint = o.lbm_endpoint;
    lo.run_dir = folder->dir();
    lo.request_timeout = o.request_timeout;
    if (lo.endpoint.empty()) lo.server_program = lbm_server_program(o);
    return lo;
  };
  // Logs where a peer is and returns its software version.
  const auto announce = [](auto& link) {
    const std::string v = link.peer_hello().software_version();
    spdlog::info("{} at {} ({}{})", link.kPeerName, link.endpoint(), v,
                 link.owns_server() ? ", log in " + link.log_path() : std::string());
    return v;
  };
  // A dem_adapter given by --dem was started by someone else: it must serve
  // the case's backend (its Hello says which, "bdl dem_adapter (NAME)").
  const auto check_backend = [&](const DemLink& dem, const std::string& version) {
    const std::string want = std::string(to_string(c.dem.backend));
    if (version.size() > 2 && version.back() == ')' && version.find(" (" + want + ")") == std::string::npos) {
      const auto open = version.rfind('(');
      throw RunError("dem_adapter at " + dem.endpoint() + " serves the " +
                     version.substr(open + 1, version.size() - open - 2) + " backend; the case asks for dem.backend " +
                     want);
    }
  };
  if (is_coupled(c.kind)) {
    return guarded([&] {
      LbmLinkOptions lo = lbm_options();
      lo.takes_turns = true;
      LbmLink lbm(lo);
      server_version = announce(lbm);
      DemLinkOptions dlo = dem_options();
      dlo.takes_turns = true;
      DemLink dem(dlo);
      dem_version = announce(dem);
      check_backend(dem, dem_version);
      try {
        // dem_adapter must give up on a silent lbm_server before the
        // orchestrator gives up on dem_adapter, so that the error names the
        // right process.
        const auto exchange_timeout = std::max(std::chrono::milliseconds(1000), o.request_timeout / 2);
        CoupledRunOptions co;
        co.terminal = stderr_is_terminal();
        co.exchange_timeout = exchange_timeout;
        co.resume = o.resume;
        // A summary that cannot be written mid-run costs its view, not the run.
        co.save_summary = [&] {
          try {
            write_summary("running", "");
          } catch (const std::exception& e) {
            spdlog::warn("could not write summary.json: {}", e.what());
          }
        };
        if (c.kind == Kind::sedimentation) {
          run_sedimentation(c, lbm, dem, *folder, summary, co);
        } else if (c.kind == Kind::sand_production) {
          run_sand_production(c, lbm, dem, *folder, summary, co);
        } else {
          PermeabilityRunOptions po{co};
          po.tolerance = c.permeability->tolerance;
          po.check_every = static_cast<std::uint64_t>(c.permeability->check_every);
          po.max_steps = static_cast<std::uint64_t>(c.permeability->max_steps);
          run_permeability(c, lbm, dem, *folder, summary, po);
        }
      } catch (const Interrupted&) {
        throw;
      } catch (const RunError& e) {
        // A child that died is the cause, whatever the other one reported
        // (dem_adapter's timeout waiting for a dead lbm_server, say).
        for (auto why : {lbm.ended(), dem.ended()}) {
          if (!why) continue;
          const std::string name = why->substr(0, why->find(' '));
          if (std::string(e.what()).rfind(name + " ", 0) == 0) throw;  // already says so
          throw RunError(*why + ", during the run");
        }
        throw;
      }
      if (auto warning = dem.shutdown()) spdlog::warn("{}", *warning);
      if (auto warning = lbm.shutdown()) spdlog::warn("{}", *warning);
    });
  }
  if (uses_dem_only(c.kind)) {
    return guarded([&] {
      DemLink dem(dem_options());
      dem_version = announce(dem);
      check_backend(dem, dem_version);
      BiaxialRunOptions bo;
      bo.terminal = stderr_is_terminal();
      run_biaxial(c, dem, *folder, summary, bo);
      if (auto warning = dem.shutdown()) spdlog::warn("{}", *warning);
    });
  }
  return guarded([&] {
    LbmLink lbm(lbm_options());
    server_version = announce(lbm);
    PoiseuilleRunOptions po;
    po.terminal = stderr_is_terminal();
    run_poiseuille(c, lbm, *folder, summary, po);
    if (auto warning = lbm.shutdown()) spdlog::warn("{}", *warning);
  });
}

int validate_command(const std::vector<std::string>& paths, const std::vector<std::string>& overrides) {
  int status = 0;
  for (const auto& path : paths) {
    auto r = try_load_case(path, overrides);
    if (r.ok()) {
      std::cout << path << ": ok (kind " << to_string(r.value->kind) << ")\n";
    } else {
      for (const auto& d : r.diagnostics) std::cerr << d.to_string() << '\n';
      status = 1;
    }
  }
  std::cout.flush();
  return status;
}

}  // namespace bdl::orchestrator
