target_sources(deepimage_lib PRIVATE Clipper.cpp TriangleSetup.cpp Rasterizer.cpp)
