# Deep image mipmapping (thesis 7.6): levels of a deep image built from the 2x2 sweep's groups.
# Its own library on top of deepimage_sampling.
add_library(deepimage_mipmap STATIC FragmentMerge.cpp DeepMipmap.cpp RegularMipmap.cpp
                                    MipmapCapture.cpp MipmapFile.cpp)
add_library(deepimage::mipmap ALIAS deepimage_mipmap)
set_target_properties(deepimage_mipmap PROPERTIES EXPORT_NAME mipmap)
target_include_directories(deepimage_mipmap PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>)
target_link_libraries(deepimage_mipmap PUBLIC deepimage::sampling deepimage::deepimage glm::glm
                                       PRIVATE $<BUILD_INTERFACE:deepimage_warnings> TBB::tbb)
