# One libFuzzer program per parser (fuzz_<target>.cpp); scripts/fuzz.sh runs each on its seed corpus
# corpus/<target>/ for a bounded time. Built only with -DRAG6D_FUZZ=ON (clang), never in CI.
# Each links the lowest library that has its parser (rag6d_bop unless named here), so the core and
# render ones build first.
set(fuzz_library_safetensors rag6d_core)
set(fuzz_library_ply rag6d_render)
set(fuzz_library_run_config rag6d_train)
file(GLOB targets CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(source ${targets})
  get_filename_component(name ${source} NAME_WE)
  string(REGEX REPLACE "^fuzz_" "" parser ${name})
  set(library rag6d_bop)
  if(DEFINED fuzz_library_${parser})
    set(library ${fuzz_library_${parser}})
  endif()
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE rag6d_flags ${library})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
