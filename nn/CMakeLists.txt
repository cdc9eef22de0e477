rag6d_library(rag6d_nn PUBLIC rag6d_core PRIVATE Eigen3::Eigen)
