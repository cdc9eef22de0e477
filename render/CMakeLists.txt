rag6d_library(rag6d_render PUBLIC Eigen3::Eigen ${OpenCV_LIBS} PRIVATE PkgConfig::OSMESA assimp::assimp TinyGLTF::TinyGLTF)
target_include_directories(rag6d_render PUBLIC ${OpenCV_INCLUDE_DIRS})
