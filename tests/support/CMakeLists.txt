# Header-only helpers shared by the test executables.
add_library(bdl_test_support INTERFACE)
add_library(bdl::test_support ALIAS bdl_test_support)
target_include_directories(bdl_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
# bdl/test/vtk.hpp inflates the snapshots' arrays.
target_link_libraries(bdl_test_support INTERFACE ZLIB::ZLIB)
