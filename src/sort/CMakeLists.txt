# The sort kernels (thesis chapters 4 and 5.3): a static library that deepimage_lib links, so the
# tests and the micro-benchmarks can use it without the rest of the renderer.
add_library(deepimage_sort STATIC BlockSort.cpp VqSort.cpp)
set_target_properties(deepimage_sort PROPERTIES EXPORT_NAME sort)
target_include_directories(deepimage_sort PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>)
# Highway's vqsort, the peer kernel (Debian libhwy-dev: libhwy-contrib).
pkg_check_modules(HWY_CONTRIB REQUIRED IMPORTED_TARGET libhwy-contrib)
target_link_libraries(deepimage_sort PRIVATE $<BUILD_INTERFACE:deepimage_warnings>
                                             PkgConfig::HWY_CONTRIB)

# The SIMD block sorts are compiled for their ISA file by file and chosen at run time
# (BlockSort.cpp), so the library still runs on any x86-64 (or non-x86) CPU.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  target_sources(deepimage_sort PRIVATE BlockSortAvx2.cpp BlockSortAvx512.cpp)
  set_source_files_properties(BlockSortAvx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2")
  set(avx512_options -mavx512f -mavx512vl)
  # GCC 12's AVX-512 intrinsics initialise their "undefined" operand from itself, which its own
  # -Wmaybe-uninitialized (or, once inlined deeply enough, -Wuninitialized) then reports inside
  # the intrinsic headers (GCC bug 105593, fixed in 13).
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    list(APPEND avx512_options -Wno-maybe-uninitialized -Wno-uninitialized)
  endif()
  set_source_files_properties(BlockSortAvx512.cpp PROPERTIES COMPILE_OPTIONS "${avx512_options}")
  target_compile_definitions(deepimage_sort PRIVATE DEEPIMAGE_SORT_X86=1)
else()
  target_compile_definitions(deepimage_sort PRIVATE DEEPIMAGE_SORT_X86=0)
endif()

if(TARGET deepimage_lib)
  target_link_libraries(deepimage_lib PRIVATE deepimage_sort)
endif()
