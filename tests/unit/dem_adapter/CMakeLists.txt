# Unit tests of bdl::dem_native: shapes and mass properties, contact geometry,
# the contact law, bonds, walls, determinism and specimen preparation.
include(GoogleTest)
add_executable(dem_unit_tests
  shape_test.cpp
  contact_geometry_test.cpp
  contact_law_test.cpp
  bond_test.cpp
  world_test.cpp
  specimen_test.cpp)
target_link_libraries(dem_unit_tests PRIVATE bdl::dem_native GTest::gtest_main bdl::warnings)
gtest_discover_tests(dem_unit_tests TEST_PREFIX "unit.dem." DISCOVERY_TIMEOUT 30
  PROPERTIES TIMEOUT 60 LABELS unit)

# The dem_adapter's request handler over the native backend, in-process.
add_executable(dem_adapter_unit_tests adapter_service_test.cpp coupling_test.cpp)
target_link_libraries(dem_adapter_unit_tests PRIVATE bdl::dem_backends bdl::test_support GTest::gtest_main
  bdl::warnings)
gtest_discover_tests(dem_adapter_unit_tests TEST_PREFIX "unit.dem_adapter." DISCOVERY_TIMEOUT 30
  PROPERTIES TIMEOUT 60 LABELS unit)

# The liggghts backend in-process (where libliggghts was found).
if(TARGET bdl::dem_liggghts)
  add_executable(liggghts_backend_unit_tests liggghts_backend_test.cpp)
  target_link_libraries(liggghts_backend_unit_tests PRIVATE bdl::dem_liggghts GTest::gtest_main bdl::warnings)
  target_compile_definitions(liggghts_backend_unit_tests PRIVATE BDL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(liggghts_backend_unit_tests TEST_PREFIX "unit.dem_adapter." DISCOVERY_TIMEOUT 30
    PROPERTIES TIMEOUT 120 LABELS unit)
endif()
