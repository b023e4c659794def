# bdl::protocol — the bdl.v1 messages and the ZeroMQ request/reply transport.
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/gen)
add_library(bdl_protocol
  bdl/v1/bdl.proto
  src/stop_signal.cpp
  src/transport.cpp)
add_library(bdl::protocol ALIAS bdl_protocol)
protobuf_generate(TARGET bdl_protocol
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR}/gen)
target_include_directories(bdl_protocol PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${CMAKE_CURRENT_BINARY_DIR}/gen)
target_link_libraries(bdl_protocol PUBLIC protobuf::libprotobuf PkgConfig::ZMQ
  PRIVATE bdl::warnings)
target_compile_definitions(bdl_protocol PRIVATE BDL_VERSION_STRING="${PROJECT_VERSION}")

# bdl::archive — the header-only binary state files of checkpoints; no
# Protobuf, so that the physics libraries can write their state with it.
add_library(bdl_archive INTERFACE)
add_library(bdl::archive ALIAS bdl_archive)
target_include_directories(bdl_archive INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
