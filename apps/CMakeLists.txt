# The rag6d program: one file per subcommand (cmd_*.cpp), registered in main.cpp.
# program_environment.cpp is a library of its own: the benchmarks' mains read the environment with it too.
add_library(rag6d_program_environment STATIC program_environment.cpp)
target_link_libraries(rag6d_program_environment PUBLIC rag6d_core PRIVATE rag6d_flags)
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM sources ${CMAKE_CURRENT_SOURCE_DIR}/program_environment.cpp)
add_executable(rag6d ${sources})
target_link_libraries(rag6d PRIVATE rag6d_train rag6d_synth rag6d_program_environment rag6d_flags)
target_compile_definitions(rag6d PRIVATE RAG6D_VERSION="${PROJECT_VERSION}" RAG6D_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
