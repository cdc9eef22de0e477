# Benchmarks (run by hand, never by ctest): each bench_*.cpp is one program.
file(GLOB benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${benches})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE rag6d_train rag6d_synth rag6d_program_environment rag6d_flags)
endforeach()
# The renderer benchmark finds the shared LM-O models by default.
if(TARGET bench_render)
  target_compile_definitions(bench_render PRIVATE RAG6D_BENCH_SHARED_DATA="${RAG6D_SHARED_DATA}")
endif()
# rag6d-bench: op cases against PyTorch (bench/compare_pytorch.py) and network training steps.
add_executable(rag6d-bench rag6d_bench.cpp op_cases.cpp network_step.cpp fma_peak.cpp)
target_link_libraries(rag6d-bench PRIVATE rag6d_train rag6d_synth rag6d_program_environment rag6d_flags)
