add_executable(lbm_unit_tests
  d2q9_test.cpp
  coverage_test.cpp
  solver_test.cpp)
# d2q9.hpp is internal to the library; the equilibrium test reads it directly.
target_include_directories(lbm_unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/lbm_server/src)
target_link_libraries(lbm_unit_tests PRIVATE bdl::lbm GTest::gtest_main bdl::warnings)
gtest_discover_tests(lbm_unit_tests TEST_PREFIX "unit.lbm." DISCOVERY_TIMEOUT 30)
