// The command line (DESIGN.md section 5) and the sweep and report commands.
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <iostream>
#include <iterator>
#include <map>
#include <optional>
#include <sstream>
#include <thread>

#include "bdl/orchestrator/case.hpp"
#include "bdl/orchestrator/child_process.hpp"
#include "bdl/orchestrator/commands.hpp"
#include "bdl/orchestrator/lbm_link.hpp"
#include "bdl/orchestrator/progress.hpp"
#include "bdl/orchestrator/recording.hpp"
#include "bdl/orchestrator/sand_production.hpp"
#include "bdl/orchestrator/signals.hpp"
#include "cli_util.hpp"

namespace bdl::orchestrator {

namespace fs = std::filesystem;

std::optional<std::string> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

int error_line(const std::string& message) {
  std::string m = message;
  std::replace(m.begin(), m.end(), '\n', ' ');
  std::cout.flush();
  std::cerr << "orchestrator: error: " << m << std::endl;
  return 1;
}

void setup_logging() {
  auto logger = spdlog::stdout_logger_mt("orchestrator");
  logger->set_pattern("[%H:%M:%S] %^%v%$");
  logger->flush_on(spdlog::level::info);
  spdlog::set_default_logger(logger);
}

// ------------------------------------------------------------------ sweep

namespace {

struct SweepItem {
  std::string case_path;
  std::string dir;
  std::string log;
  std::string case_yaml;  // the case as its run would record it (case.yaml)
  // LIGGGHTS backend: the script's text as its run would read it now, or the
  // reason it cannot be read (then the case runs, and its run says why).
  std::optional<std::string> liggghts_script;
  std::string liggghts_unreadable;
  // With --skip-done, a case that writes checkpoints: resumed when its folder
  // holds an unfinished run of it (sweep_resume_checkpoint).
  std::optional<Case> resumable;
  bool loadable = false;
  std::optional<ChildProcess> child;
  std::chrono::steady_clock::time_point started;
  std::optional<ExitStatus> status;
  double seconds = 0;
};

// The combined table of a sweep: one row per case, the top-level numbers,
// strings and nulls of each summary.json as columns (their union, in order of
// first appearance), written next to the run folders as sweep.csv.
std::string write_sweep_table(const std::vector<SweepItem>& items) {
  std::vector<std::string> columns{"case", "dir"};
  std::vector<nlohmann::ordered_json> summaries;
  for (const auto& it : items) {
    nlohmann::ordered_json j;
    std::ifstream in(fs::path(it.dir) / "summary.json");
    if (in) j = nlohmann::ordered_json::parse(in, nullptr, false);
    if (j.is_discarded() || !j.is_object()) j = nlohmann::ordered_json::object();
    for (const auto& [k, v] : j.items()) {
      if ((v.is_primitive()) && std::find(columns.begin(), columns.end(), k) == columns.end()) columns.push_back(k);
    }
    summaries.push_back(std::move(j));
  }
  fs::path parent = fs::weakly_canonical(fs::absolute(items.front().dir)).parent_path();
  for (const auto& it : items) {
    const fs::path p = fs::weakly_canonical(fs::absolute(it.dir)).parent_path();
    if (p != parent) parent = fs::current_path();  // no common parent: the working directory
  }
  const fs::path out = parent / "sweep.csv";
  std::ofstream f(out);
  const auto cell = [](std::string t) {
    if (t.find_first_of(",\"\n") == std::string::npos) return t;
    std::string q = "\"";
    for (char ch : t) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
    return q + "\"";
  };
  for (std::size_t k = 0; k < columns.size(); ++k) f << (k ? "," : "") << columns[k];
  f << "\n";
  for (std::size_t i = 0; i < items.size(); ++i) {
    f << cell(items[i].case_path) << "," << cell(items[i].dir);
    for (std::size_t k = 2; k < columns.size(); ++k) {
      f << ",";
      const auto& j = summaries[i];
      if (!j.contains(columns[k]) || j[columns[k]].is_null()) continue;
      const auto& v = j[columns[k]];
      f << cell(v.is_string() ? v.get<std::string>() : v.dump());
    }
    f << "\n";
  }
  f.flush();  // a full disk shows at the flush, not at the last <<
  if (!f) throw std::runtime_error("cannot write " + out.string());
  return out.string();
}

// The text without its comment lines (those starting with '#').
std::string without_comment_lines(const std::string& text) {
  std::string out, line;
  std::istringstream in(text);
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] == '#') continue;
    out += line;
    out += '\n';
  }
  return out;
}

// dir/summary.json, or nullopt with the reason (`why`) when there is none to read.
std::optional<nlohmann::json> read_summary(const fs::path& d, std::string& why) {
  std::ifstream in(d / "summary.json");
  if (!in) {
    why = "no summary.json";
    return std::nullopt;
  }
  auto s = nlohmann::json::parse(in, nullptr, false);
  if (s.is_discarded() || !s.is_object()) {
    why = "summary.json is not readable";
    return std::nullopt;
  }
  return s;
}

std::string status_of(const nlohmann::json& s) {
  return s.contains("status") && s["status"].is_string() ? s["status"].get<std::string>() : std::string();
}

bool same_case(const fs::path& d, const std::string& case_yaml) {
  const auto was = read_file((d / "case.yaml").string());
  return was && without_comment_lines(*was) == without_comment_lines(case_yaml);
}

}  // namespace

std::string sweep_resume_checkpoint(const std::string& dir, const Case& c) {
  std::string why;
  const auto s = read_summary(dir, why);
  if (!s || (status_of(*s) != "failed" && status_of(*s) != "running")) return "";
  const auto ck = checkpoint_dir(RunFolder(dir));
  if (!ck) return "";
  const auto text = read_file((fs::path(*ck) / "run.json").string());
  const auto j = text ? nlohmann::json::parse(*text, nullptr, false) : nlohmann::json();
  if (!j.is_object() || !j.contains("case") || j["case"] != case_fingerprint(c)) return "";
  return *ck;
}

std::string sweep_rerun_reason(const std::string& dir, const std::string& case_yaml,
                               const std::optional<std::string>& liggghts_script) {
  const fs::path d(dir);
  std::string why;
  const auto read = read_summary(d, why);
  if (!read) return why;
  const nlohmann::json& s = *read;
  const std::string status = status_of(s);
  if (status != "ok") return "its last run is " + (status.empty() ? std::string("of unknown status") : status);
  const auto recorded = [&](const char* key) {
    if (!s.contains("versions") || !s["versions"].is_object()) return std::string();
    const auto& v = s["versions"];
    return v.contains(key) && v[key].is_string() ? v[key].get<std::string>() : std::string();
  };
  const std::string bdl = recorded("bdl"), build = recorded("build");
  if (bdl != version() || build != build_id()) {
    return "it was run by " + (bdl.empty() ? std::string("?") : bdl) + " build " + (build.empty() ? "?" : build) +
           ", this is " + version() + " build " + build_id();
  }
  if (!fs::exists(d / "case.yaml")) return "no case.yaml";
  if (!same_case(d, case_yaml)) return "the case differs from the one it ran";
  if (liggghts_script) {
    // The case names the script by path; what the run read is in the folder.
    const auto ran = read_file((d / kLiggghtsScriptCopy).string());
    if (!ran) return std::string("no ") + kLiggghtsScriptCopy + " (the LIGGGHTS script it ran is not recorded)";
    if (*ran != *liggghts_script) return "the LIGGGHTS script differs from the one it ran";
  }
  return "";
}

int sweep_command(const SweepOptions& o) {
  std::vector<SweepItem> items;
  std::map<std::string, std::string> dirs;  // canonical output folder -> case
  int problems = 0;
  for (const auto& path : o.case_paths) {
    SweepItem it;
    it.case_path = path;
    auto r = try_load_case(path, o.overrides);
    if (!r.ok()) {
      for (const auto& d : r.diagnostics) std::cerr << d.to_string() << '\n';
      ++problems;
    } else {
      it.dir = output_dir_of(*r.value);
      it.case_yaml = emit_case_yaml(*r.value);
      if (o.skip_done && r.value->kind == Kind::sand_production && r.value->dem.backend == DemBackend::native)
        it.resumable = *r.value;
      if (o.skip_done && reads_liggghts_script(*r.value)) {
        const std::string& script = r.value->dem.liggghts->script;
        it.liggghts_script = read_file(script);
        if (!it.liggghts_script) it.liggghts_unreadable = "cannot read its LIGGGHTS script '" + script + "'";
      }
      const std::string key = fs::weakly_canonical(fs::absolute(it.dir)).string();
      if (auto prev = dirs.find(key); prev != dirs.end()) {
        error_line(path + " and " + prev->second + " both write to " + it.dir);
        ++problems;
      } else {
        dirs[key] = path;
        it.loadable = true;
      }
    }
    items.push_back(std::move(it));
  }
  if (problems) return error_line("sweep not started: " + std::to_string(problems) + " case(s) have problems");
  std::vector<bool> skip(items.size(), false);
  std::vector<bool> resume(items.size(), false);
  if (o.skip_done) {
    if (std::string(build_id()).ends_with("-dirty")) {
      spdlog::warn("--skip-done: this build is of a modified tree ({}); a run by another modified build of the "
                   "same commit counts as done",
                   build_id());
    }
    for (std::size_t i = 0; i < items.size(); ++i) {
      const std::string why = !items[i].liggghts_unreadable.empty()
                                  ? items[i].liggghts_unreadable
                                  : sweep_rerun_reason(items[i].dir, items[i].case_yaml, items[i].liggghts_script);
      skip[i] = why.empty();
      const std::string ck = skip[i] || !items[i].resumable ? std::string()
                                                            : sweep_resume_checkpoint(items[i].dir, *items[i].resumable);
      resume[i] = !ck.empty();
      if (skip[i]) {
        spdlog::info("[{}/{}] {}: done before, not run again ({})", i + 1, items.size(), items[i].case_path,
                     items[i].dir);
      } else if (resume[i]) {
        spdlog::info("[{}/{}] {}: {}, resumes from {}", i + 1, items.size(), items[i].case_path, why, ck);
      } else if (fs::exists(items[i].dir)) {
        spdlog::info("[{}/{}] {}: runs again: {}", i + 1, items.size(), items[i].case_path, why);
      }
    }
  }

  const std::string self = self_executable();
  const std::size_t total = items.size();
  std::size_t next = 0, running = 0, done = 0, failed = 0, skipped = 0;
  SignalScope signals;
  auto label = [&](std::size_t i) {
    return "[" + std::to_string(i + 1) + "/" + std::to_string(total) + "] " + items[i].case_path;
  };
  while (done < total) {
    if (int sig = stop_signal()) {
      for (auto& it : items) {
        if (it.child && it.child->running()) it.child->terminate(std::chrono::milliseconds(10000));
      }
      error_line("sweep interrupted by " + signal_name(sig) + " after " + std::to_string(done) + " of " +
                 std::to_string(total) + " cases");
      return 128 + sig;
    }
    while (running < o.jobs && next < total) {
      auto& it = items[next];
      if (skip[next]) {
        it.status = ExitStatus{true, 0, 0};
        ++done;
        ++skipped;
        ++next;
        continue;
      }
      std::error_code ec;
      fs::create_directories(it.dir, ec);
      it.log = (fs::path(it.dir) / "run.log").string();
      SpawnOptions so;
      so.program = self;
      if (resume[next]) {
        // The checkpoint holds the case; of the overrides only the thread
        // counts may differ from it, and a resume takes them anew. The log
        // of the earlier session is kept unless a run holds the folder now
        // (its resume then refuses the folder with one line).
        try {
          RunFolder folder(it.dir);
          folder.claim();
          folder.keep_previous_log("run");
        } catch (const std::exception&) {
        }
        so.args = {"resume", it.dir, "--set", "dem.threads=" + std::to_string(it.resumable->dem.threads),
                   "--set", "lbm.threads=" + std::to_string(it.resumable->lbm.threads)};
      } else {
        so.args = {"run", it.case_path};
        for (const auto& s : o.overrides) {
          so.args.push_back("--set");
          so.args.push_back(s);
        }
      }
      so.output_path = it.log;
      try {
        it.child = ChildProcess::spawn(so);
        it.started = std::chrono::steady_clock::now();
        ++running;
        spdlog::info("{}: {}, output in {}", label(next), resume[next] ? "resumed" : "started", it.dir);
      } catch (const std::exception& e) {
        it.status = ExitStatus{true, 127, 0};
        ++done;
        ++failed;
        spdlog::info("{}: failed: {}", label(next), e.what());
      }
      ++next;
    }
    bool any = false;
    for (std::size_t i = 0; i < total; ++i) {
      auto& it = items[i];
      if (!it.child || it.status) continue;
      if (auto st = it.child->poll()) {
        it.status = st;
        it.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - it.started).count();
        --running;
        ++done;
        any = true;
        if (st->success()) {
          spdlog::info("{}: ok ({})", label(i), format_duration(it.seconds));
        } else {
          ++failed;
          std::string why = last_line_of(it.log);
          if (why.empty()) why = "orchestrator run " + st->describe();
          spdlog::info("{}: failed ({}): {} (log in {})", label(i), format_duration(it.seconds), why, it.log);
        }
      }
    }
    if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  bool table_written = true;
  try {
    spdlog::info("combined table: {}", write_sweep_table(items));
  } catch (const std::exception& e) {
    error_line(std::string("sweep table: ") + e.what());
    table_written = false;
  }
  if (failed) {
    return error_line(std::to_string(failed) + " of " + std::to_string(total) + " cases failed");
  }
  if (!table_written) return 1;  // its one line is printed above
  if (skipped) {
    spdlog::info("all {} cases ok ({} run now, {} done before)", total, total - skipped, skipped);
  } else {
    spdlog::info("all {} cases ok", total);
  }
  return 0;
}

// ------------------------------------------------------------------ report

int report_command(const std::string& dir) {
  if (!fs::is_directory(dir)) return error_line("report: " + dir + " is not a folder");
  std::vector<fs::path> candidates;
  if (const char* env = std::getenv("BDL_TOOLS_DIR"); env && *env) {
    candidates.push_back(fs::path(env) / "plot_report.py");
  } else {
    candidates.push_back(fs::path(BDL_SOURCE_DIR) / "tools" / "plot_report.py");
    try {  // build/bin/orchestrator -> <repo>/tools
      candidates.push_back(fs::path(self_executable()).parent_path().parent_path().parent_path() / "tools" /
                           "plot_report.py");
    } catch (...) {
    }
  }
  fs::path script;
  for (const auto& c : candidates) {
    if (fs::is_regular_file(c)) {
      script = c;
      break;
    }
  }
  if (script.empty()) {
    std::string where;
    for (const auto& c : candidates) where += (where.empty() ? "" : ", ") + c.string();
    return error_line("report: plot_report.py not found (looked for " + where +
                      "); set BDL_TOOLS_DIR to the folder that holds it");
  }
  const std::string python = "/usr/bin/python3";
  if (::access(python.c_str(), X_OK) != 0) return error_line("report: " + python + " not found");
  SpawnOptions so;
  so.program = python;
  so.args = {script.string(), dir};
  so.new_process_group = false;  // Ctrl-C reaches the script too
  try {
    auto child = ChildProcess::spawn(so);
    const ExitStatus st = child.wait();
    if (st.success()) return 0;
    if (!st.exited) return error_line("report: plot_report.py " + st.describe());
    return st.code;  // the script has said why on standard error
  } catch (const std::exception& e) {
    return error_line(std::string("report: ") + e.what());
  }
}

// ------------------------------------------------------------------ command line

int main_cli(int argc, char** argv) {
  setup_logging();
  CLI::App app{"bdl orchestrator: runs coupled DEM-LBM cases (sand production and its validation tests)",
               "orchestrator"};
  app.set_version_flag("--version", std::string("bdl ") + version() + " (build " + build_id() + ")");
  app.require_subcommand(1);

  RunOptions run;
  auto* run_cmd = app.add_subcommand("run", "run one case");
  run_cmd->add_option("case", run.case_path, "case file (YAML)")->required();
  run_cmd->add_option("--out", run.out_dir, "output folder (default: output.dir of the case)");
  run_cmd->add_option("--set", run.overrides, "override a case key, e.g. --set lbm.tau=0.6 (repeatable)")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
  auto* lbm_opt = run_cmd->add_option("--lbm", run.lbm_endpoint, "connect to this lbm_server instead of starting one");
  auto* dem_opt = run_cmd->add_option("--dem", run.dem_endpoint, "connect to this dem_adapter instead of starting one");
  (void)lbm_opt;
  (void)dem_opt;
  double timeout_s = 60;
  run_cmd->add_option("--timeout", timeout_s, "seconds a process may take to answer one request (default 60)")
      ->check(CLI::Range(1.0, 86400.0));

  RunOptions resume;
  resume.resume = true;
  std::string resume_dir;
  auto* resume_cmd = app.add_subcommand(
      "resume",
      "go on with a sand_production run from the checkpoint in its folder (written after every pressure segment)");
  resume_cmd->add_option("dir", resume_dir, "the run folder")->required();
  resume_cmd->add_option("--set", resume.overrides, "dem.threads or lbm.threads only (results do not depend on them)")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
  resume_cmd->add_option("--lbm", resume.lbm_endpoint, "connect to this lbm_server instead of starting one");
  resume_cmd->add_option("--dem", resume.dem_endpoint, "connect to this dem_adapter instead of starting one");
  double resume_timeout_s = 60;
  resume_cmd->add_option("--timeout", resume_timeout_s, "seconds a process may take to answer one request (default 60)")
      ->check(CLI::Range(1.0, 86400.0));

  std::vector<std::string> validate_paths, validate_sets;
  auto* val_cmd = app.add_subcommand("validate", "check case files without running them");
  val_cmd->add_option("case", validate_paths, "case file(s)")->required();
  val_cmd->add_option("--set", validate_sets, "override a case key (repeatable)")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);

  SweepOptions sweep;
  auto* sweep_cmd = app.add_subcommand("sweep", "run several cases, one output folder each");
  sweep_cmd->add_option("cases", sweep.case_paths, "case files")->required();
  sweep_cmd->add_option("--jobs,-j", sweep.jobs, "cases run at the same time (default 1)")
      ->check(CLI::Range(1u, 256u));
  sweep_cmd->add_option("--set", sweep.overrides, "override a key in every case (repeatable)")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
  sweep_cmd->add_flag("--skip-done", sweep.skip_done,
                      "do not run again a case whose folder holds a finished (ok) run of the same case by this build; "
                      "resume one whose folder holds an unfinished run of it with a checkpoint");

  std::string report_dir;
  auto* report_cmd = app.add_subcommand(
      "report", "plots (PNG) from a finished run, or the study's Fig. 9 layout from a folder of biaxial runs");
  report_cmd->add_option("dir", report_dir, "run folder, or a folder of biaxial/ucs run folders (one figure of all)")
      ->required();

  if (argc > 1 && argv[1][0] != '-') {
    const std::string cmd = argv[1];
    if (cmd != "run" && cmd != "resume" && cmd != "validate" && cmd != "sweep" && cmd != "report") {
      return error_line("unknown command '" + cmd +
                        "' (run, resume, validate, sweep or report; see orchestrator --help)") +
             1;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::cerr << "orchestrator: error: " << e.what() << " (see orchestrator --help)" << std::endl;
    return 2;
  }

  try {
    if (*run_cmd) {
      run.request_timeout = std::chrono::milliseconds(static_cast<std::int64_t>(timeout_s * 1000));
      return run_command(run);
    }
    if (*resume_cmd) {
      resume.case_path = (fs::path(resume_dir) / "case.yaml").string();
      resume.out_dir = resume_dir;
      resume.request_timeout = std::chrono::milliseconds(static_cast<std::int64_t>(resume_timeout_s * 1000));
      return run_command(resume);
    }
    if (*val_cmd) return validate_command(validate_paths, validate_sets);
    if (*sweep_cmd) return sweep_command(sweep);
    if (*report_cmd) return report_command(report_dir);
  } catch (const CaseError& e) {
    for (const auto& d : e.diagnostics()) std::cerr << d.to_string() << '\n';
    return 1;
  } catch (const std::exception& e) {
    return error_line(e.what());
  }
  return error_line("no command given (run, resume, validate, sweep or report)");
}

}  // namespace bdl::orchestrator
