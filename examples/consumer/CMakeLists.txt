# A program that uses an installed deepimage the way any CMake project would:
#   cmake -S examples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=/where/deepimage/is
#   cmake --build build-consumer && build-consumer/oit_tori out.png
cmake_minimum_required(VERSION 3.25)
project(deepimage_consumer LANGUAGES CXX)

find_package(deepimage 0.1 REQUIRED)

add_executable(oit_tori oit_tori.cpp)
target_link_libraries(oit_tori PRIVATE deepimage::deepimage)

# The same frame on the OpenGL backend (headless EGL), compared with the CPU's.
add_executable(oit_tori_gl oit_tori_gl.cpp)
target_link_libraries(oit_tori_gl PRIVATE deepimage::gl)
