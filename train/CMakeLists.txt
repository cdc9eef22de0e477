rag6d_library(rag6d_train PUBLIC rag6d_models rag6d_pose rag6d_render ${OpenCV_LIBS} PRIVATE Eigen3::Eigen)
target_include_directories(rag6d_train PUBLIC ${OpenCV_INCLUDE_DIRS})
