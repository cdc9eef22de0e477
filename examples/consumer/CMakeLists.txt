# A program of another project using the installed rag6d package:
#   cmake -S examples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=PREFIX && cmake --build build-consumer
cmake_minimum_required(VERSION 3.18)
project(rag6d_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(rag6d CONFIG REQUIRED)
foreach(library core nn models render pose bop synth train)
  if(NOT TARGET rag6d::${library})
    message(FATAL_ERROR "the rag6d package has no target rag6d::${library}")
  endif()
endforeach()

add_executable(rag6d_consumer main.cpp)
target_link_libraries(rag6d_consumer PRIVATE rag6d::bop rag6d::nn)
