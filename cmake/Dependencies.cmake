# Finds every external dependency; a missing one stops configuration with the Debian package to install.
# The installed package finds the same ones again (cmake/rag6dConfig.cmake.in).

include(GNUInstallDirs)

macro(rag6d_require found package)
  if(NOT ${found})
    message(FATAL_ERROR "rag6d: missing dependency. Install it with: sudo apt-get install ${package}  (or run scripts/install-deps.sh)")
  endif()
endmacro()

find_package(Eigen3 3.3 QUIET NO_MODULE)
rag6d_require(Eigen3_FOUND libeigen3-dev)

find_package(nlohmann_json 3 QUIET)
rag6d_require(nlohmann_json_FOUND nlohmann-json3-dev)

find_package(OpenCV QUIET COMPONENTS core imgproc imgcodecs calib3d)
rag6d_require(OpenCV_FOUND libopencv-dev)

find_package(assimp QUIET)
rag6d_require(assimp_FOUND libassimp-dev)

find_package(TinyGLTF QUIET)
rag6d_require(TinyGLTF_FOUND libtinygltf-dev)

find_package(meshoptimizer QUIET)
rag6d_require(meshoptimizer_FOUND libmeshoptimizer-dev)

find_package(PkgConfig QUIET)
rag6d_require(PKG_CONFIG_FOUND pkg-config)
pkg_check_modules(OSMESA QUIET IMPORTED_TARGET osmesa)
rag6d_require(OSMESA_FOUND libosmesa6-dev)

# MPI is optional: without it `rag6d train` runs as one process (train/process_group.h).
set(MPI_CXX_SKIP_MPICXX ON)  # the C API only (the C++ bindings are deprecated)
find_package(MPI QUIET COMPONENTS CXX)
option(RAG6D_MPI "Data-parallel training across processes with MPI (mpirun -np K rag6d train)" ${MPI_CXX_FOUND})
if(RAG6D_MPI)
  rag6d_require(MPI_CXX_FOUND "libopenmpi-dev openmpi-bin")
endif()

if(RAG6D_BUILD_TESTS)
  find_package(Catch2 2 QUIET)
  rag6d_require(Catch2_FOUND catch2)
endif()

# rag6d_library(NAME [PUBLIC deps...] [PRIVATE deps...]): one static library per top-level folder, built
# from the folder's .cpp files (globbed, so adding a file needs no CMake edit). Headers are included
# as "folder/file.h" from the repository root, and installed in that layout under include/rag6d/.
# rag6d_NAME is also rag6d::NAME, in this build as in the installed package (cmake/Package.cmake).
# Position-independent, so that the Python module (python/) and consumers' shared libraries can
# link it. rag6d_flags stays in this build: consumers inherit no -march=native and no warnings.
function(rag6d_library name)
  cmake_parse_arguments(ARG "" "" "PUBLIC;PRIVATE" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  file(GLOB headers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.h)
  add_library(${name} STATIC ${sources} ${CMAKE_SOURCE_DIR}/cmake/empty.cpp)
  string(REGEX REPLACE "^rag6d_" "" short_name ${name})
  add_library(rag6d::${short_name} ALIAS ${name})
  set_target_properties(${name} PROPERTIES EXPORT_NAME ${short_name} POSITION_INDEPENDENT_CODE ON)
  target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/rag6d>)
  target_link_libraries(${name} PUBLIC ${ARG_PUBLIC} PRIVATE $<BUILD_INTERFACE:rag6d_flags> ${ARG_PRIVATE})
  get_filename_component(folder ${CMAKE_CURRENT_SOURCE_DIR} NAME)
  install(TARGETS ${name} EXPORT rag6dTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(FILES ${headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/rag6d/${folder})
endfunction()
