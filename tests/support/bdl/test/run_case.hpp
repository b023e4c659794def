// Runs `orchestrator run CASE --out DIR EXTRA...` for the validation tests and
// returns its summary.json. The run folder and log are kept (and named in the
// failure) when the test has failed, removed otherwise.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace bdl::test {

// `case_file` is relative to the source tree; `tag` names the run folder.
inline nlohmann::json run_orchestrator_case(const std::string& orchestrator, const std::string& source_dir,
                                            const std::string& case_file, const std::string& tag,
                                            const std::string& extra = "") {
  namespace fs = std::filesystem;
  const fs::path out = fs::temp_directory_path() / ("bdl-validation-" + tag + "-" + std::to_string(::getpid()));
  const std::string cmd = orchestrator + " run " + source_dir + "/" + case_file + " --out " + out.string() + " " +
                          extra + " > " + out.string() + ".log 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream in(out / "summary.json");
  nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << "no summary.json in " << out;
  EXPECT_EQ(rc, 0) << cmd << "\n(see " << out.string() << ".log)";
  if (!j.is_discarded()) EXPECT_EQ(j.value("status", ""), "ok") << out;
  if (!::testing::Test::HasFailure()) {
    fs::remove_all(out);
    fs::remove(out.string() + ".log");
  }
  return j;
}

}  // namespace bdl::test
