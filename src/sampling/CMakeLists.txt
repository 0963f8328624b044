# Deep images as geometry (thesis chapter 7): fragment geometry, connectivity and the 2x2
# sweep. Its own library on top of deepimage_lib, so the OIT core does not carry it.
add_library(deepimage_sampling STATIC FragmentGeometry.cpp Connect.cpp TileSweep.cpp
                                      RayPrimitives.cpp PixelTraversal.cpp SpaceLeaping.cpp
                                      DeepRaycast.cpp GeometryCapture.cpp)
add_library(deepimage::sampling ALIAS deepimage_sampling)
set_target_properties(deepimage_sampling PROPERTIES EXPORT_NAME sampling)
target_include_directories(deepimage_sampling PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>)
target_link_libraries(deepimage_sampling PUBLIC deepimage::deepimage glm::glm
                                         PRIVATE $<BUILD_INTERFACE:deepimage_warnings> TBB::tbb)
