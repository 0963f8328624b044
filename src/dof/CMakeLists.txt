target_sources(deepimage_lib PRIVATE ThinLens.cpp HfrKernel.cpp HfrPyramid.cpp HfrComposite.cpp)
