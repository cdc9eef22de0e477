rag6d_library(rag6d_models PUBLIC rag6d_nn PRIVATE Eigen3::Eigen)
