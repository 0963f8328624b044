# The util layer (issue 17): what the library, the CLI and the tests share. Comparison first.
target_sources(deepimage_lib PRIVATE ImageCompare.cpp Flip.cpp)
