# One libFuzzer program per parser (fuzz_<target>.cpp); scripts/fuzz.sh runs each on its seed corpus
# corpus/<target>/ for a bounded time. Built only with -DRAG6D_FUZZ=ON (clang), never in CI.
file(GLOB targets CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(source ${targets})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE rag6d_flags rag6d_train)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
