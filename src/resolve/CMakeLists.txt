target_sources(deepimage_lib PRIVATE ReferenceResolve.cpp Technique.cpp Presort.cpp
                                     ResolveLfb.cpp)
