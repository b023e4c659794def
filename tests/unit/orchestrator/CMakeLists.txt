# Unit tests of bdl::orchestrator: case schema, profile analysis, child
# processes, and `run` against an in-process stand-in for lbm_server.
include(GoogleTest)
add_executable(orchestrator_unit_tests
  biaxial_test.cpp
  case_test.cpp
  child_process_test.cpp
  dem_link_test.cpp
  poiseuille_test.cpp
  progress_test.cpp
  run_test.cpp
  permeability_test.cpp
  recording_test.cpp
  sand_production_test.cpp
  sedimentation_test.cpp
  sweep_test.cpp)
target_link_libraries(orchestrator_unit_tests PRIVATE bdl::orchestrator bdl::test_support GTest::gtest_main bdl::warnings)
target_compile_definitions(orchestrator_unit_tests PRIVATE BDL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(orchestrator_unit_tests TEST_PREFIX "unit.orchestrator." DISCOVERY_TIMEOUT 30
  PROPERTIES TIMEOUT 60 LABELS unit)
