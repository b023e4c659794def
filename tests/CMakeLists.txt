add_subdirectory(support)
add_subdirectory(unit)
add_subdirectory(integration)
add_subdirectory(validation)
