# Eigen is private: it stays out of core's public headers so that the rest of the build stays fast.
rag6d_library(rag6d_core PUBLIC nlohmann_json::nlohmann_json PRIVATE Eigen3::Eigen)
# Threads come from core/parallel.h's own pool; OpenMP only vectorises the `omp simd` loops (no runtime).
target_compile_options(rag6d_core PRIVATE -fopenmp-simd)
