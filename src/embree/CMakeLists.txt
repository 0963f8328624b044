# The Embree peer (issue 7), a library of its own so that a consumer of the core library
# (deepimage::deepimage) does not need Embree: deepimage::embree links it. The public include
# folder comes with deepimage_lib.
add_library(deepimage_embree STATIC EmbreeRenderer.cpp HitAttributes.cpp DofReference.cpp)
add_library(deepimage::embree ALIAS deepimage_embree)
set_target_properties(deepimage_embree PROPERTIES EXPORT_NAME embree)
target_include_directories(deepimage_embree PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(deepimage_embree PUBLIC deepimage_lib
                                       PRIVATE $<BUILD_INTERFACE:deepimage_warnings> embree)
# Rounds like the peer's scalar path: no fused multiply-adds (see src/raster/CMakeLists.txt).
set_source_files_properties(HitAttributes.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
