// DemLink's failures name dem_adapter and how its child ended.
#include <gtest/gtest.h>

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

}  // namespace
}  // namespace bdl::orchestrator
