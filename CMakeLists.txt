cmake_minimum_required(VERSION 3.18)
project(rag6d VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RAG6D_PORTABLE "Build portable binaries (no -march=native)" OFF)
option(RAG6D_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(RAG6D_BUILD_TESTS "Build the Catch2 test suite" ON)
option(RAG6D_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only; implies RAG6D_SANITIZE)" OFF)

# Flags for our own targets only; no -ffast-math anywhere (kernels rely on IEEE semantics for NaN checks).
# -fno-math-errno keeps IEEE results and only drops errno from math functions (nothing here reads
# it): without it a loop calling std::sqrt keeps a branch per element and does not vectorise.
add_library(rag6d_flags INTERFACE)
target_compile_options(rag6d_flags INTERFACE -Wall -Wextra -Wno-unused-parameter -fno-math-errno
  $<$<CONFIG:Release>:-O3> $<$<AND:$<CONFIG:Release>,$<NOT:$<BOOL:${RAG6D_PORTABLE}>>>:-march=native>)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # The libraries are position-independent (cmake/Dependencies.cmake); this keeps GCC inlining and
  # optimising across their exported functions as it does in a non-PIC build.
  target_compile_options(rag6d_flags INTERFACE -fno-semantic-interposition)
endif()
# GCC 12 reports false 'may be used uninitialized' warnings inside its own AVX-512 intrinsics when
# Eigen is built with -march=native (GCC bug 105593, fixed in GCC 13): every user of the Eigen
# headers of pose/ (tests, bench) instantiates the same code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(rag6d_flags INTERFACE -Wno-maybe-uninitialized)
endif()
if(RAG6D_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "rag6d: RAG6D_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  set(RAG6D_SANITIZE ON)
  # Coverage feedback for the fuzzer in all our code; the fuzz targets add the libFuzzer main.
  target_compile_options(rag6d_flags INTERFACE -fsanitize=fuzzer-no-link)
  target_link_options(rag6d_flags INTERFACE -fsanitize=fuzzer-no-link)
endif()
if(RAG6D_SANITIZE)
  # Undefined behaviour aborts (no recovery) so that a test or fuzz input that triggers it fails.
  target_compile_options(rag6d_flags INTERFACE -fsanitize=address,undefined -fno-sanitize-recover=all
    -fno-omit-frame-pointer -g)
  target_link_options(rag6d_flags INTERFACE -fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)
include(Dependencies)

# Where the shared real data lives (tests that need it skip when it is absent).
set(RAG6D_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "Folder with the shared LM-O data")

# Dependencies point one way: core <- nn <- models <- train <- apps; render, pose, bop and synth stand
# beside (pose above render, bop above pose, synth above bop, all below train).
add_subdirectory(core)
add_subdirectory(nn)
add_subdirectory(render)
add_subdirectory(pose)
add_subdirectory(bop)
add_subdirectory(synth)
add_subdirectory(models)
add_subdirectory(train)
add_subdirectory(apps)
add_subdirectory(python)
add_subdirectory(bench)
include(Package)

if(RAG6D_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RAG6D_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
