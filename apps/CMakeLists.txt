# The rag6d program: one file per subcommand (cmd_*.cpp), registered in main.cpp.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(rag6d ${sources})
target_link_libraries(rag6d PRIVATE rag6d_train rag6d_synth rag6d_flags)
target_compile_definitions(rag6d PRIVATE RAG6D_VERSION="${PROJECT_VERSION}" RAG6D_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
