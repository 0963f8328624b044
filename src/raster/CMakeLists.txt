target_sources(deepimage_lib PRIVATE Clipper.cpp TriangleSetup.cpp Rasterizer.cpp SpanShader.cpp
                                     CoveredRows.cpp)
# The span shader must round exactly like the scalar path: no fused multiply-adds, which
# Highway's AVX2 and AVX-512 targets would otherwise allow.
set_source_files_properties(SpanShader.cpp TARGET_DIRECTORY deepimage_lib PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
pkg_check_modules(HWY REQUIRED IMPORTED_TARGET libhwy)
target_link_libraries(deepimage_lib PRIVATE PkgConfig::HWY)
