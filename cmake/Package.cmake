# The installed package: headers, the static libraries, the deepimage CLI, and a CMake config
# so that a consumer writes find_package(deepimage 0.1 REQUIRED) and links deepimage::deepimage
# (the CPU backend, scenes, deep images, EXR) or deepimage::gl (the OpenGL backend).
# examples/consumer is such a project; tests/PackageTest.cmake builds it against an install.
include(CMakePackageConfigHelpers)

set(DEEPIMAGE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/deepimage)
install(TARGETS deepimage_lib deepimage_sort deepimage_gl deepimage_sampling EXPORT deepimageTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
# deepimage::sampling (deep images as geometry): its headers as "sampling/...".
install(DIRECTORY src/sampling DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
install(TARGETS deepimage RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/deepimage DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT deepimageTargets NAMESPACE deepimage:: DESTINATION ${DEEPIMAGE_CMAKE_DIR})
configure_package_config_file(cmake/deepimageConfig.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/deepimageConfig.cmake
                              INSTALL_DESTINATION ${DEEPIMAGE_CMAKE_DIR})
# 0.x: a minor version may break the interface, so only the same minor version is compatible.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/deepimageConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/deepimageConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/deepimageConfigVersion.cmake
        DESTINATION ${DEEPIMAGE_CMAKE_DIR})
