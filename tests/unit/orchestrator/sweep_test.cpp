// `orchestrator sweep --skip-done`: when a case's folder counts as holding a
// finished run of it, the reason it runs again when not, and when it resumes.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "bdl/orchestrator/case.hpp"
#include "bdl/orchestrator/commands.hpp"
#include "bdl/orchestrator/sand_production.hpp"
#include "bdl/test/files.hpp"

namespace bdl::orchestrator {
namespace {

namespace fs = std::filesystem;

const std::string kCase = std::string(BDL_SOURCE_DIR) + "/cases/poiseuille/bgk_h5mm.yaml";

// A run folder as `orchestrator run` leaves it: case.yaml with its comment
// header, summary.json with the status and the versions of this build.
void finished_run(const fs::path& dir, const std::string& case_yaml, const std::string& status = "ok",
                  const std::string& build = build_id()) {
  fs::create_directories(dir);
  std::ofstream(dir / "case.yaml") << "# bdl " << version() << ": the case as run, from somewhere\n" << case_yaml;
  nlohmann::json s = {{"kind", "poiseuille"}, {"status", status},
                      {"versions", {{"bdl", version()}, {"build", build}, {"protocol", 1}}}};
  std::ofstream(dir / "summary.json") << s.dump(2);
}

std::string case_yaml(const std::vector<std::string>& overrides = {}) {
  auto r = try_load_case(kCase, overrides);
  EXPECT_TRUE(r.ok());
  return emit_case_yaml(*r.value);
}

TEST(Sweep, AFinishedRunOfTheSameCaseByThisBuildIsDone) {
  test::TempDir tmp("bdl-sweep");
  const fs::path dir = tmp.path() / "run";
  finished_run(dir, case_yaml());
  EXPECT_EQ(sweep_rerun_reason(dir.string(), case_yaml()), "");
}

TEST(Sweep, EachReasonToRunAgainIsNamed) {
  test::TempDir tmp("bdl-sweep");
  const std::string yaml = case_yaml();
  EXPECT_EQ(sweep_rerun_reason((tmp.path() / "none").string(), yaml), "no summary.json");

  const fs::path failed = tmp.path() / "failed";
  finished_run(failed, yaml, "failed");
  EXPECT_EQ(sweep_rerun_reason(failed.string(), yaml), "its last run is failed");

  // A run killed hard leaves "running" behind.
  const fs::path killed = tmp.path() / "killed";
  finished_run(killed, yaml, "running");
  EXPECT_EQ(sweep_rerun_reason(killed.string(), yaml), "its last run is running");

  const fs::path other_build = tmp.path() / "other_build";
  finished_run(other_build, yaml, "ok", "0123456789ab");
  EXPECT_NE(sweep_rerun_reason(other_build.string(), yaml).find("it was run by " + std::string(version()) +
                                                                  " build 0123456789ab"),
            std::string::npos);

  const fs::path changed = tmp.path() / "changed";
  finished_run(changed, yaml);
  EXPECT_EQ(sweep_rerun_reason(changed.string(), case_yaml({"lbm.tau=0.7"})), "the case differs from the one it ran");

  const fs::path garbled = tmp.path() / "garbled";
  fs::create_directories(garbled);
  std::ofstream(garbled / "summary.json") << "{ not json";
  EXPECT_EQ(sweep_rerun_reason(garbled.string(), yaml), "summary.json is not readable");

  const fs::path no_case = tmp.path() / "no_case";
  finished_run(no_case, yaml);
  fs::remove(no_case / "case.yaml");
  EXPECT_EQ(sweep_rerun_reason(no_case.string(), yaml), "no case.yaml");
}

TEST(Sweep, ALiggghtsRunIsDoneOnlyWithTheSameScriptText) {
  test::TempDir tmp("bdl-sweep");
  const std::string yaml = case_yaml();
  const std::string script = "units si\ndimension 2\n";
  const fs::path dir = tmp.path() / "liggghts";
  finished_run(dir, yaml);
  // A run from before the script was recorded cannot count as done.
  EXPECT_EQ(sweep_rerun_reason(dir.string(), yaml, script),
            "no liggghts.in (the LIGGGHTS script it ran is not recorded)");
  std::ofstream(dir / "liggghts.in", std::ios::binary) << script;
  EXPECT_EQ(sweep_rerun_reason(dir.string(), yaml, script), "");
  // One byte more: the case file names the same path, the run read another text.
  EXPECT_EQ(sweep_rerun_reason(dir.string(), yaml, script + " "), "the LIGGGHTS script differs from the one it ran");
  // A native case does not look at the copy.
  EXPECT_EQ(sweep_rerun_reason(dir.string(), yaml), "");
}

const std::string kRing = std::string(BDL_SOURCE_DIR) + "/cases/ci/sand_production.yaml";

Case ring_case(const std::vector<std::string>& overrides = {}) {
  auto r = try_load_case(kRing, overrides);
  EXPECT_TRUE(r.ok());
  return *r.value;
}

// A checkpoint folder as a sand_production run of `c` writes it (run.json last).
void checkpoint_at(const fs::path& dir, const Case& c, std::uint64_t cycle) {
  fs::create_directories(dir);
  std::ofstream(dir / "dem.state") << "dem";
  std::ofstream(dir / "lbm.state") << "lbm";
  std::ofstream(dir / "run.json") << nlohmann::json({{"format", 2}, {"case", case_fingerprint(c)}, {"cycle", cycle}})
                                         .dump();
}

TEST(Sweep, AnUnfinishedRunOfTheSameCaseWithACheckpointIsResumed) {
  test::TempDir tmp("bdl-sweep");
  const Case c = ring_case();
  const std::string yaml = emit_case_yaml(c);
  for (const char* status : {"failed", "running"}) {
    const fs::path dir = tmp.path() / status;
    finished_run(dir, yaml, status);
    EXPECT_EQ(sweep_resume_checkpoint(dir.string(), c), "") << status << ": no checkpoint yet";
    checkpoint_at(dir / "checkpoint", c, 4000);
    EXPECT_EQ(sweep_resume_checkpoint(dir.string(), c), (dir / "checkpoint").string()) << status;
    // Killed while swapping a newer one in: the latest whole one.
    checkpoint_at(dir / "checkpoint.new", c, 6000);
    EXPECT_EQ(sweep_resume_checkpoint(dir.string(), c), (dir / "checkpoint.new").string()) << status;
    // Other thread counts change no result; another case is run afresh.
    EXPECT_EQ(sweep_resume_checkpoint(dir.string(), ring_case({"lbm.threads=2", "dem.threads=2"})),
              (dir / "checkpoint.new").string())
        << status;
    EXPECT_EQ(sweep_resume_checkpoint(dir.string(), ring_case({"lbm.tau=0.7"})), "") << status;
  }
  // A finished run is done, not resumed; a folder without a summary has no run.
  const fs::path ok = tmp.path() / "ok";
  finished_run(ok, yaml);
  checkpoint_at(ok / "checkpoint", c, 4000);
  EXPECT_EQ(sweep_resume_checkpoint(ok.string(), c), "");
  fs::remove(ok / "summary.json");
  EXPECT_EQ(sweep_resume_checkpoint(ok.string(), c), "");
  EXPECT_EQ(sweep_resume_checkpoint((tmp.path() / "none").string(), c), "");
  EXPECT_FALSE(fs::exists(tmp.path() / "none"));
}

}  // namespace
}  // namespace bdl::orchestrator
