rag6d_library(rag6d_pose PUBLIC rag6d_render ${OpenCV_LIBS} PRIVATE Eigen3::Eigen)
target_include_directories(rag6d_pose PUBLIC ${OpenCV_INCLUDE_DIRS})
# GCC 12 reports false 'may be used uninitialized' warnings inside its own AVX-512 intrinsics when
# Eigen is built with -march=native (GCC bug 105593, fixed in GCC 13). PUBLIC, because every user of
# these headers (tests, bench) instantiates the same Eigen code; it belongs in rag6d_flags eventually.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(rag6d_pose PUBLIC -Wno-maybe-uninitialized)
endif()
