# dem_adapter as a real process over ipc:// (native backend; the liggghts
# backend's refusal).
include(GoogleTest)
add_executable(dem_adapter_integration_tests dem_adapter_test.cpp)
target_link_libraries(dem_adapter_integration_tests PRIVATE bdl::protocol bdl::test_support GTest::gtest_main bdl::warnings)
target_compile_definitions(dem_adapter_integration_tests PRIVATE
  BDL_DEM_ADAPTER_EXE="$<TARGET_FILE:dem_adapter>")
add_dependencies(dem_adapter_integration_tests dem_adapter)
gtest_discover_tests(dem_adapter_integration_tests TEST_PREFIX "integration.dem_adapter." DISCOVERY_TIMEOUT 30
  PROPERTIES TIMEOUT 120 LABELS integration)
