# Validation: physics against analytic solutions and cited references, each
# file naming its source and tolerance.
add_executable(lbm_validation_tests lbm_channel_test.cpp)
target_link_libraries(lbm_validation_tests PRIVATE bdl::lbm GTest::gtest_main bdl::warnings)
gtest_discover_tests(lbm_validation_tests TEST_PREFIX "validation.lbm." DISCOVERY_TIMEOUT 30
  PROPERTIES TIMEOUT 300)

add_executable(poiseuille_validation_tests poiseuille_test.cpp)
target_link_libraries(poiseuille_validation_tests PRIVATE bdl::test_support nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(poiseuille_validation_tests PRIVATE
  BDL_ORCHESTRATOR_EXE="$<TARGET_FILE:orchestrator>"
  BDL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(poiseuille_validation_tests orchestrator lbm_server)
gtest_discover_tests(poiseuille_validation_tests TEST_PREFIX "validation.poiseuille." DISCOVERY_TIMEOUT 30
  PROPERTIES TIMEOUT 600)

add_executable(biaxial_validation_tests biaxial_test.cpp)
target_link_libraries(biaxial_validation_tests PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(biaxial_validation_tests PRIVATE
  BDL_ORCHESTRATOR_EXE="$<TARGET_FILE:orchestrator>"
  BDL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(biaxial_validation_tests orchestrator dem_adapter)
gtest_discover_tests(biaxial_validation_tests TEST_PREFIX "validation.biaxial." DISCOVERY_TIMEOUT 30
  PROPERTIES TIMEOUT 300)

add_executable(sedimentation_validation_tests sedimentation_test.cpp)
target_link_libraries(sedimentation_validation_tests PRIVATE bdl::test_support nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(sedimentation_validation_tests PRIVATE
  BDL_ORCHESTRATOR_EXE="$<TARGET_FILE:orchestrator>"
  BDL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  BDL_HAVE_LIGGGHTS=$<BOOL:${LIGGGHTS_FOUND}>)
add_dependencies(sedimentation_validation_tests orchestrator lbm_server dem_adapter)
gtest_discover_tests(sedimentation_validation_tests TEST_PREFIX "validation.sedimentation." DISCOVERY_TIMEOUT 30
  PROPERTIES TIMEOUT 300)

add_executable(permeability_validation_tests permeability_test.cpp)
target_link_libraries(permeability_validation_tests PRIVATE bdl::test_support nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(permeability_validation_tests PRIVATE
  BDL_ORCHESTRATOR_EXE="$<TARGET_FILE:orchestrator>"
  BDL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(permeability_validation_tests orchestrator lbm_server dem_adapter)
gtest_discover_tests(permeability_validation_tests TEST_PREFIX "validation.permeability." DISCOVERY_TIMEOUT 30
  PROPERTIES TIMEOUT 300)

add_executable(sand_production_validation_tests sand_production_test.cpp)
target_link_libraries(sand_production_validation_tests PRIVATE bdl::test_support nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(sand_production_validation_tests PRIVATE
  BDL_ORCHESTRATOR_EXE="$<TARGET_FILE:orchestrator>"
  BDL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  BDL_HAVE_LIGGGHTS=$<BOOL:${LIGGGHTS_FOUND}>)
add_dependencies(sand_production_validation_tests orchestrator lbm_server dem_adapter)
# Each trend test runs six coupled rings one after the other: 431-448 s and,
# on a slower day of the same 2-core machine, 564 s at ctest -j2. The timeout
# only guards against a hang, so it keeps a margin over that spread.
gtest_discover_tests(sand_production_validation_tests TEST_PREFIX "validation.sand_production." DISCOVERY_TIMEOUT 30
  PROPERTIES TIMEOUT 900)

# The native DEM's specimen preparation (placement, compaction, bonding,
# drilling, hold) on a reduced ring and rectangle, in-process.
add_executable(dem_specimen_validation_tests ring_specimen_test.cpp)
target_link_libraries(dem_specimen_validation_tests PRIVATE bdl::dem_native GTest::gtest_main bdl::warnings)
gtest_discover_tests(dem_specimen_validation_tests TEST_PREFIX "validation.dem." DISCOVERY_TIMEOUT 30
  PROPERTIES TIMEOUT 300)
