target_sources(deepimage_lib PRIVATE EmbreeRenderer.cpp)
