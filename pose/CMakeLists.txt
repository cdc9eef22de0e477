rag6d_library(rag6d_pose PUBLIC rag6d_render ${OpenCV_LIBS} PRIVATE Eigen3::Eigen)
target_include_directories(rag6d_pose PUBLIC ${OpenCV_INCLUDE_DIRS})
