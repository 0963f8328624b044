cmake_minimum_required(VERSION 3.25)
project(deepimage VERSION 0.1.0 LANGUAGES C CXX)

# Real-time deep image rendering and exact order-independent transparency (Knowles 2015).
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(DEEPIMAGE_WERROR "Treat warnings as errors" ON)
option(DEEPIMAGE_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(DEEPIMAGE_BUILD_TESTS "Build the tests" ON)

find_package(glm REQUIRED)
find_package(TBB REQUIRED)
find_package(assimp REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PNG REQUIRED)
# The Embree peer backend (issue 7): exact transparency by ray tracing, an oracle and a baseline.
# Optional: without Embree the target deepimage::embree is not built and the registry lists the
# backend as unavailable. The tests need it.
option(DEEPIMAGE_EMBREE "Build the Embree peer backend (deepimage::embree)" ON)
if(DEEPIMAGE_EMBREE)
  find_package(embree 3 REQUIRED)
elseif(DEEPIMAGE_BUILD_TESTS)
  message(FATAL_ERROR "the tests check the backends against the Embree peer: "
                      "-DDEEPIMAGE_EMBREE=OFF needs -DDEEPIMAGE_BUILD_TESTS=OFF")
endif()
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

add_library(deepimage_warnings INTERFACE)
target_compile_options(deepimage_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor -Wno-missing-field-initializers)
# GCC 12 reports false -Wrestrict positives inside libstdc++'s string concatenation at -O2
# (GCC bug 105329); the warning is noise there, not a finding in this code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(deepimage_warnings INTERFACE -Wno-restrict)
endif()
if(DEEPIMAGE_WERROR)
  target_compile_options(deepimage_warnings INTERFACE -Werror)
endif()
if(DEEPIMAGE_SANITIZE)
  target_compile_options(deepimage_warnings INTERFACE -fsanitize=address,undefined
                         -fno-omit-frame-pointer)
  target_link_options(deepimage_warnings INTERFACE -fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
add_subdirectory(src)
add_subdirectory(src/backend)
add_subdirectory(apps/deepimage)
add_subdirectory(bench)
# cmake --install: the library as a CMake package (find_package(deepimage)) and the CLI.
include(cmake/Package.cmake)

if(DEEPIMAGE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
