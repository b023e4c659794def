# Integration tests of the orchestrator: the real orchestrator and lbm_server
# executables as separate processes (with dem_adapter for coupled runs).
include(GoogleTest)
add_executable(orchestrator_integration_tests orchestrator_test.cpp coupled_test.cpp)
target_link_libraries(orchestrator_integration_tests PRIVATE bdl::orchestrator bdl::test_support GTest::gtest_main bdl::warnings)
target_compile_definitions(orchestrator_integration_tests PRIVATE
  BDL_ORCHESTRATOR_EXE="$<TARGET_FILE:orchestrator>"
  BDL_LBM_SERVER_EXE="$<TARGET_FILE:lbm_server>"
  BDL_DEM_ADAPTER_EXE="$<TARGET_FILE:dem_adapter>"
  BDL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  BDL_HAVE_LIGGGHTS=$<BOOL:${LIGGGHTS_FOUND}>)
add_dependencies(orchestrator_integration_tests orchestrator lbm_server dem_adapter)
gtest_discover_tests(orchestrator_integration_tests TEST_PREFIX "integration.orchestrator." DISCOVERY_TIMEOUT 30
  PROPERTIES TIMEOUT 120 LABELS integration)
