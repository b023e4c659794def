# Integration tests: the real executables as separate processes over ZeroMQ.
add_executable(lbm_server_integration_tests lbm_server_test.cpp)
target_link_libraries(lbm_server_integration_tests PRIVATE bdl::protocol bdl::test_support GTest::gtest_main bdl::warnings)
target_compile_definitions(lbm_server_integration_tests PRIVATE
  BDL_LBM_SERVER_EXE="$<TARGET_FILE:lbm_server>")
add_dependencies(lbm_server_integration_tests lbm_server)
gtest_discover_tests(lbm_server_integration_tests TEST_PREFIX "integration.lbm_server." DISCOVERY_TIMEOUT 30
  PROPERTIES TIMEOUT 120)

# The contract every server process keeps, run over each server executable.
if(TARGET dem_adapter)
  add_executable(server_contract_tests server_contract_test.cpp)
  target_link_libraries(server_contract_tests PRIVATE bdl::protocol bdl::test_support GTest::gtest_main
    bdl::warnings)
  target_compile_definitions(server_contract_tests PRIVATE
    BDL_LBM_SERVER_EXE="$<TARGET_FILE:lbm_server>"
    BDL_DEM_ADAPTER_EXE="$<TARGET_FILE:dem_adapter>")
  add_dependencies(server_contract_tests lbm_server dem_adapter)
  gtest_discover_tests(server_contract_tests TEST_PREFIX "integration.contract." DISCOVERY_TIMEOUT 30
    PROPERTIES TIMEOUT 120)
endif()

add_subdirectory(orchestrator)
if(TARGET dem_adapter)
  add_subdirectory(dem_adapter)
endif()

# Both services in one process, counting heap allocations per exchange.
if(TARGET bdl::dem_adapter AND TARGET bdl::lbm_service)
  add_executable(coupling_allocation_tests coupling_allocation_test.cpp)
  target_link_libraries(coupling_allocation_tests PRIVATE bdl::dem_backends bdl::lbm_service bdl::test_support
    GTest::gtest_main bdl::warnings)
  gtest_discover_tests(coupling_allocation_tests TEST_PREFIX "integration.coupling." DISCOVERY_TIMEOUT 30
    PROPERTIES TIMEOUT 120)
endif()
