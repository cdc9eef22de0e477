# Eigen is private: it stays out of core's public headers so that the rest of the build stays fast.
rag6d_library(rag6d_core PUBLIC OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json PRIVATE Eigen3::Eigen)
