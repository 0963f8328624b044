target_sources(deepimage_lib PRIVATE ReferenceResolve.cpp Technique.cpp Presort.cpp
                                     ResolveLfb.cpp CompositeBatch.cpp)
# Blending in SIMD lanes must round exactly like overStep: no fused multiply-adds.
set_source_files_properties(CompositeBatch.cpp TARGET_DIRECTORY deepimage_lib PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
