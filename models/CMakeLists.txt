rag6d_library(rag6d_models PUBLIC rag6d_nn rag6d_render PRIVATE Eigen3::Eigen)
