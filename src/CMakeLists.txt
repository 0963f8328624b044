# The library: one target, its sources listed by each module's own CMakeLists.
add_library(deepimage_lib STATIC)
add_library(deepimage::deepimage ALIAS deepimage_lib)
set_target_properties(deepimage_lib PROPERTIES OUTPUT_NAME deepimage EXPORT_NAME deepimage)
target_include_directories(deepimage_lib PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                                $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                           PRIVATE ${PROJECT_SOURCE_DIR}/src)
# The public headers are C++20 (std::bit_cast, defaulted comparisons): consumers compile so too.
target_compile_features(deepimage_lib PUBLIC cxx_std_20)
target_compile_definitions(deepimage_lib PRIVATE
                           DEEPIMAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(deepimage_lib
  PUBLIC glm::glm TBB::tbb
  PRIVATE $<BUILD_INTERFACE:deepimage_warnings> assimp::assimp OpenEXR::OpenEXR nlohmann_json::nlohmann_json
          PNG::PNG PkgConfig::STB)

add_subdirectory(scene)
add_subdirectory(raster)
add_subdirectory(lfb)
add_subdirectory(sort)
add_subdirectory(resolve)
add_subdirectory(deep)
add_subdirectory(io)
if(DEEPIMAGE_EMBREE)
  add_subdirectory(embree)
endif()
add_subdirectory(gl)
add_subdirectory(util)
add_subdirectory(sampling)
add_subdirectory(mipmap)
add_subdirectory(dof)
add_subdirectory(approx)
