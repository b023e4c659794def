# Integration tests: the real executables as separate processes over ZeroMQ.
add_executable(lbm_server_integration_tests lbm_server_test.cpp)
target_link_libraries(lbm_server_integration_tests PRIVATE bdl::protocol GTest::gtest_main bdl::warnings)
target_compile_definitions(lbm_server_integration_tests PRIVATE
  BDL_LBM_SERVER_EXE="$<TARGET_FILE:lbm_server>")
add_dependencies(lbm_server_integration_tests lbm_server)
gtest_discover_tests(lbm_server_integration_tests TEST_PREFIX "integration.lbm_server." DISCOVERY_TIMEOUT 30
  PROPERTIES TIMEOUT 120)
add_subdirectory(orchestrator)
