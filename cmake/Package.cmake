# The installed package: headers, the static libraries, the deepimage CLI, and a CMake config
# so that a consumer writes find_package(deepimage 0.1 REQUIRED) and links deepimage::deepimage
# (the CPU backend, scenes, deep images, EXR), deepimage::gl (the OpenGL backend),
# deepimage::embree (the Embree peer; only it needs Embree) or deepimage::backend (all of them
# behind include/deepimage/Backend.h).
# examples/consumer is such a project; tests/PackageTest.cmake builds it against an install.
include(CMakePackageConfigHelpers)

set(DEEPIMAGE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/deepimage)
set(deepimage_installed_libraries deepimage_lib deepimage_sort deepimage_gl deepimage_backend
                                  deepimage_sampling)
if(TARGET deepimage_embree)
  list(APPEND deepimage_installed_libraries deepimage_embree)
endif()
install(TARGETS ${deepimage_installed_libraries} EXPORT deepimageTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
# deepimage::sampling (deep images as geometry): its headers as "sampling/...".
install(DIRECTORY src/sampling DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
install(TARGETS deepimage RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/deepimage DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT deepimageTargets NAMESPACE deepimage:: DESTINATION ${DEEPIMAGE_CMAKE_DIR})
# The config finds Embree only when the package has deepimage::embree.
if(TARGET deepimage_embree)
  set(DEEPIMAGE_PACKAGE_HAS_EMBREE ON)
else()
  set(DEEPIMAGE_PACKAGE_HAS_EMBREE OFF)
endif()
configure_package_config_file(cmake/deepimageConfig.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/deepimageConfig.cmake
                              INSTALL_DESTINATION ${DEEPIMAGE_CMAKE_DIR})
# 0.x: a minor version may break the interface, so only the same minor version is compatible.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/deepimageConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/deepimageConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/deepimageConfigVersion.cmake
        DESTINATION ${DEEPIMAGE_CMAKE_DIR})
