rag6d_library(rag6d_pose PUBLIC rag6d_render ${OpenCV_LIBS} PRIVATE Eigen3::Eigen)
