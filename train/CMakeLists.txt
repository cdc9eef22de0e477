rag6d_library(rag6d_train PUBLIC rag6d_models rag6d_synth rag6d_bop rag6d_pose rag6d_render ${OpenCV_LIBS} PRIVATE Eigen3::Eigen)
if(RAG6D_MPI)
  # Only train/process_group.cpp talks to MPI.
  target_link_libraries(rag6d_train PRIVATE MPI::MPI_CXX)
  target_compile_definitions(rag6d_train PRIVATE RAG6D_WITH_MPI)
endif()
