target_sources(deepimage_lib PRIVATE DeepImage.cpp DepthComplexity.cpp)
