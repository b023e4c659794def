// DemLink's failures name dem_adapter and how its child ended.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "bdl/orchestrator/dem_link.hpp"
#include "bdl/test/files.hpp"

namespace bdl::orchestrator {
namespace {

TEST(DemLink, AChildThatExitsBeforeHelloIsReportedByNameWithItsStatus) {
  bdl::test::TempDir tmp("bdl-demlink");
  DemLinkOptions o;
  o.adapter_program = "/bin/false";
  o.run_dir = tmp.path().string();
  o.start_timeout = std::chrono::milliseconds(5000);
  try {
    DemLink link(o);
    FAIL() << "no error";
  } catch (const RunError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("dem_adapter exited with status 1 before answering Hello", 0), 0u) << m;
    EXPECT_NE(m.find("dem_adapter.log"), std::string::npos) << m;
  }
}

TEST(DemLink, AnEndpointThatNobodyServesTimesOutNamingDemAdapter) {
  bdl::test::TempDir tmp("bdl-demlink");
  DemLinkOptions o;
  o.endpoint = "ipc://" + (tmp.path() / "nobody.sock").string();
  o.start_timeout = std::chrono::milliseconds(600);
  try {
    DemLink link(o);
    FAIL() << "no error";
  } catch (const RunError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("dem_adapter did not answer Hello", 0), 0u) << m;
  }
}

// The servers of a coupled run take turns on the same cores, so their
// OpenMP threads must not spin while the other computes; a server alone
// keeps OpenMP's default. The child here is a script that prints its
// environment to the log and exits (before Hello, so the link fails).
TEST(DemLink, AChildThatTakesTurnsWaitsPassivelyAndOneAloneKeepsTheDefault) {
  if (std::getenv("OMP_WAIT_POLICY") != nullptr) GTEST_SKIP() << "OMP_WAIT_POLICY is set here; a user's setting wins";
  for (bool turns : {true, false}) {
    bdl::test::TempDir tmp("bdl-demlink");
    const auto script = tmp.path() / "print_env.sh";
    std::ofstream(script) << "#!/bin/sh\nenv\n";
    std::filesystem::permissions(script, std::filesystem::perms::owner_all);
    DemLinkOptions o;
    o.adapter_program = script.string();
    o.run_dir = tmp.path().string();
    o.start_timeout = std::chrono::milliseconds(5000);
    o.takes_turns = turns;
    EXPECT_THROW(DemLink link(o), RunError);
    const std::string env = bdl::test::slurp(tmp.path() / "dem_adapter.log");
    EXPECT_NE(env.find("PATH="), std::string::npos) << env;  // the script ran
    EXPECT_EQ(env.find("OMP_WAIT_POLICY=passive") != std::string::npos, turns) << (turns ? "takes turns" : "alone");
  }
}

}  // namespace
}  // namespace bdl::orchestrator
