# The synthetic-data generator: built-in objects, scene layout, textures, distractors, lighting.
rag6d_library(rag6d_synth PUBLIC rag6d_bop rag6d_render ${OpenCV_LIBS} PRIVATE Eigen3::Eigen)
