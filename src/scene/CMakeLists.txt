target_sources(deepimage_lib PRIVATE Camera.cpp Scene.cpp Texture.cpp DataPaths.cpp
                                     SceneLibrary.cpp)
add_subdirectory(loaders)
add_subdirectory(procedural)
