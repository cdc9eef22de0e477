rag6d_library(rag6d_nn PUBLIC rag6d_core nlohmann_json::nlohmann_json PRIVATE Eigen3::Eigen)
