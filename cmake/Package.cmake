# The installed CMake package: `cmake --install build --prefix P` puts the libraries, their headers
# (P/include/rag6d/<folder>/<file>.h, included as "folder/file.h"), the rag6d program and
# P/lib/cmake/rag6d/; another project then does find_package(rag6d CONFIG REQUIRED) and links
# rag6d::core, rag6d::nn, ... (examples/consumer/).
include(CMakePackageConfigHelpers)

install(TARGETS rag6d EXPORT rag6dTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
set(RAG6D_PACKAGE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/rag6d)
install(EXPORT rag6dTargets NAMESPACE rag6d:: DESTINATION ${RAG6D_PACKAGE_DIR})
configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/rag6dConfig.cmake.in
  ${CMAKE_BINARY_DIR}/rag6dConfig.cmake INSTALL_DESTINATION ${RAG6D_PACKAGE_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/rag6dConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/rag6dConfig.cmake ${CMAKE_BINARY_DIR}/rag6dConfigVersion.cmake
  DESTINATION ${RAG6D_PACKAGE_DIR})
