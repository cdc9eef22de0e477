# tinygltf is used header-only (compiled in render/gltf_reader.cpp); its packaged shared library is not linked.
rag6d_library(rag6d_render PUBLIC rag6d_core Eigen3::Eigen ${OpenCV_LIBS} PRIVATE PkgConfig::OSMESA assimp::assimp meshoptimizer::meshoptimizer nlohmann_json::nlohmann_json)
target_include_directories(rag6d_render PRIVATE $<TARGET_PROPERTY:TinyGLTF::TinyGLTF,INTERFACE_INCLUDE_DIRECTORIES>)
