target_sources(deepimage_lib PRIVATE EmbreeRenderer.cpp HitAttributes.cpp)
# Rounds like the peer's scalar path: no fused multiply-adds (see src/raster/CMakeLists.txt).
set_source_files_properties(HitAttributes.cpp TARGET_DIRECTORY deepimage_lib PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
