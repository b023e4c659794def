# bdl::liggghts — Debian's libliggghts-dev (LIGGGHTS 3.8 as a library) with the
# MPI it was built against. Defines LIGGGHTS_FOUND. Its headers are old and
# noisy, so they are SYSTEM includes and the warnings they raise are silenced
# for whoever includes them.
find_path(LIGGGHTS_INCLUDE_DIR NAMES lammps.h fix_lb_coupling_onetoone.h PATH_SUFFIXES liggghts)
find_library(LIGGGHTS_LIBRARY NAMES liggghts)
find_package(MPI COMPONENTS CXX QUIET)
if(LIGGGHTS_INCLUDE_DIR AND LIGGGHTS_LIBRARY AND MPI_CXX_FOUND)
  set(LIGGGHTS_FOUND TRUE)
  add_library(bdl_liggghts INTERFACE)
  target_include_directories(bdl_liggghts SYSTEM INTERFACE ${LIGGGHTS_INCLUDE_DIR})
  target_link_libraries(bdl_liggghts INTERFACE ${LIGGGHTS_LIBRARY} MPI::MPI_CXX)
  target_compile_options(bdl_liggghts INTERFACE -Wno-deprecated-declarations -Wno-unused-parameter)
  add_library(bdl::liggghts ALIAS bdl_liggghts)
  message(STATUS "LIGGGHTS: ${LIGGGHTS_LIBRARY}")
else()
  set(LIGGGHTS_FOUND FALSE)
  message(STATUS "LIGGGHTS: libliggghts-dev or MPI not found; the liggghts backend and peer are not built")
endif()
