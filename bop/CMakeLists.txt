# The BOP toolkit in C++: dataset files, COCO RLE, GT info, pose-error scoring and the BOP19 evaluation.
rag6d_library(rag6d_bop PUBLIC rag6d_pose rag6d_render ${OpenCV_LIBS} PRIVATE Eigen3::Eigen)
