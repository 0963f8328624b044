# Reprojection quality against direct renders (docs/BENCHMARKS.md): a plain program.
add_executable(deepimage_reproject_quality ReprojectQuality.cpp)
target_include_directories(deepimage_reproject_quality PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(deepimage_reproject_quality PRIVATE deepimage_sampling deepimage_warnings)
# Approximate OIT against the exact resolve (issue 21): a plain program that prints tables.
add_executable(deepimage_approx_bench ApproxOitBench.cpp)
target_include_directories(deepimage_approx_bench PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(deepimage_approx_bench PRIVATE deepimage::deepimage deepimage_warnings)

# Google Benchmark micro-benchmarks. Optional: without the library the rest still builds.
find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "Google Benchmark not found: deepimage_sort_bench is not built")
  return()
endif()

add_executable(deepimage_sort_bench SortKernelsBench.cpp)
target_link_libraries(deepimage_sort_bench PRIVATE deepimage_sort deepimage_warnings
                                                   benchmark::benchmark)

add_executable(deepimage_raycast_bench DeepRaycastBench.cpp)
target_link_libraries(deepimage_raycast_bench PRIVATE deepimage_sampling deepimage_warnings TBB::tbb
                                                      benchmark::benchmark)

add_executable(deepimage_mipmap_bench DeepMipmapBench.cpp)
target_link_libraries(deepimage_mipmap_bench PRIVATE deepimage_mipmap deepimage_warnings TBB::tbb
                                                     benchmark::benchmark)
