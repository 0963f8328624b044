target_sources(deepimage_lib PRIVATE AtomicFile.cpp PngIO.cpp ExrIO.cpp FlatExrReader.cpp
                             ImageIO.cpp DeepExrWriter.cpp DeepExrReader.cpp DeepExrCamera.cpp VolumeSamples.cpp
                             DeepMerge.cpp)
