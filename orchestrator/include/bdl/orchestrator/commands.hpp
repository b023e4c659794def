// The orchestrator's commands (DESIGN.md section 5). Each returns the process
// exit status: 0 only when the command did all it was asked; otherwise it has
// written one clear line per problem on standard error.
#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace bdl::orchestrator {

struct Case;

// The software version ("0.1.0").
const char* version();
// The commit the binaries were built from: 12 hex digits, "-dirty" when the
// tracked files differed from it, "unknown" outside a git checkout.
const char* build_id();

struct RunOptions {
  std::string case_path;
  std::vector<std::string> overrides;  // --set KEY=VALUE, in order
  std::string out_dir;                 // --out; empty: output.dir of the case
  std::string lbm_endpoint;            // --lbm; empty: start lbm_server as a child
  std::string dem_endpoint;            // --dem; empty: start dem_adapter when the kind needs one
  // The lbm_server executable; empty: $BDL_LBM_SERVER, else next to this executable.
  std::string lbm_server_program;
  // The dem_adapter executable; empty: $BDL_DEM_ADAPTER, else next to this executable.
  std::string dem_adapter_program;
  std::chrono::milliseconds request_timeout{60000};
  // orchestrator resume: case_path is the folder's case.yaml and out_dir the
  // folder; the run goes on from its checkpoint (sand_production.hpp).
  // Overrides may name dem.threads and lbm.threads only.
  bool resume = false;
};

// orchestrator run CASE.yaml [--out DIR] [--set KEY=VALUE]... [--lbm EP --dem EP]
// orchestrator resume DIR [--set dem.threads=N] [--set lbm.threads=N] [--lbm EP --dem EP]
int run_command(const RunOptions& options);

// orchestrator validate CASE.yaml...: "CASE.yaml: ok (kind poiseuille)" on
// standard output, or every problem on standard error and status 1.
int validate_command(const std::vector<std::string>& case_paths, const std::vector<std::string>& overrides);

struct SweepOptions {
  std::vector<std::string> case_paths;
  std::vector<std::string> overrides;  // applied to every case
  unsigned jobs = 1;                   // cases run at the same time
  bool skip_done = false;              // --skip-done
};

// Whether a run of the case reads `dem.liggghts.script` (and keeps it as
// liggghts.in): a kind with grains, on the LIGGGHTS backend.
bool reads_liggghts_script(const Case& c);

// Why a case must run again, or "" when `dir` holds a finished run of it: its
// summary.json says "ok" and was written by this build (bdl version and build
// id), its case.yaml holds the same case (`case_yaml`, as emit_case_yaml
// writes it; the comment lines are not compared), and, for a case on the
// LIGGGHTS backend (`liggghts_script`: the script's text as the run would read
// it), the folder's liggghts.in (the script as that run read it) is the same
// text byte for byte.
std::string sweep_rerun_reason(const std::string& dir, const std::string& case_yaml,
                               const std::optional<std::string>& liggghts_script = std::nullopt);

// The checkpoint `orchestrator resume` would go on from when `dir` holds an
// unfinished run of case `c` (summary.json's status "failed" or "running", a
// checkpoint written for this case as case_fingerprint compares it: the
// thread counts may differ), or "" when it holds none: a long sweep stopped
// part way loses no more than a segment of each case it had started.
std::string sweep_resume_checkpoint(const std::string& dir, const Case& c);

// orchestrator sweep CASE.yaml... [--jobs N] [--skip-done]: one child
// `orchestrator run` per case, each in its own output folder with its log in
// run.log there. With --skip-done a case whose folder already holds a
// finished run of it (sweep_rerun_reason returns "") is not run again, and
// one whose folder holds an unfinished run of it with a checkpoint
// (sweep_resume_checkpoint) is resumed (`orchestrator resume`; the earlier
// run.log kept as run.1.log, ...).
int sweep_command(const SweepOptions& options);

// orchestrator report DIR: tools/plot_report.py DIR with /usr/bin/python3.
int report_command(const std::string& dir);

// The whole command line (CLI11); what main() calls.
int main_cli(int argc, char** argv);

}  // namespace bdl::orchestrator
