find_package(GTest REQUIRED)
include(GoogleTest)
# GlShaderTest runs probe compute shaders itself.
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)

add_executable(deepimage_tests
  TestScenes.cpp
  RasterizerTest.cpp
  SpanShaderTest.cpp
  ClippingTest.cpp
  InterpolationTest.cpp
  ReferenceResolveTest.cpp
  DeterminismTest.cpp
  DeepImageTest.cpp
  DepthComplexityTest.cpp
  LfbTest.cpp
  LfbSceneTest.cpp
  SortKernelsTest.cpp
  TechniqueTest.cpp
  CompositeBatchTest.cpp
  ProceduralScenesTest.cpp
  LoaderTest.cpp
  ObjPlainParserTest.cpp
  TextureTest.cpp
  NormalsTest.cpp
  MeshCacheTest.cpp
  ColourTest.cpp
  CliTest.cpp
  WritePathTest.cpp
  HostileInputTest.cpp
  DeepExrTest.cpp
  OiioInteropTest.cpp
  EmbreeTest.cpp
  EmbreeShadingTest.cpp
  EmbreePeersTest.cpp
  GlTestSupport.cpp
  GlBackendTest.cpp
  GlGeometryCaptureTest.cpp
  GlShaderTest.cpp
  GlCliTest.cpp
  LayoutMemoryTest.cpp
  ImageCompareTest.cpp
  ConnectivityTest.cpp
  RaycastPrimitivesTest.cpp
  DeepRaycastTest.cpp
  DeepMipmapTest.cpp
  DeepMipmapFileTest.cpp
  BackendTest.cpp
  GeometryCaptureTest.cpp
  DeepExrGeometryTest.cpp
  ReprojectTest.cpp
  DofThinLensTest.cpp
  DofHfrTest.cpp
  DofHfrCompositeTest.cpp
  DofCliTest.cpp
  DofRaysTest.cpp
  DofLayersTest.cpp
  DofReferenceTest.cpp
  DofHdrTest.cpp

  ApproxOitTest.cpp
  ApproxOitCliTest.cpp
  ApproxOitMomentsTest.cpp
  ApproxOitOrderTest.cpp
  ApproxOitTableTest.cpp
  ImageCompareFlipTest.cpp)
target_include_directories(deepimage_tests PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(deepimage_tests PRIVATE
  DEEPIMAGE_CLI="$<TARGET_FILE:deepimage>" DEEPIMAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(deepimage_tests PRIVATE deepimage::backend deepimage_sort
                                              deepimage_sampling deepimage_mipmap deepimage_dof
                                              deepimage_warnings
                                              GTest::gtest_main nlohmann_json::nlohmann_json
                                              OpenEXR::OpenEXR PkgConfig::EPOXY)
add_dependencies(deepimage_tests deepimage)
# The suite leaves the user's mesh cache alone (MeshCacheTest turns it on in a folder of its own).
gtest_discover_tests(deepimage_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 600 ENVIRONMENT DEEPIMAGE_NO_CACHE=1)

# The CMake package: install, then build examples/consumer against it. (A sanitized build's
# libraries need the sanitizer runtimes at link time, which the package does not carry.)
if(NOT DEEPIMAGE_SANITIZE)
  add_test(NAME Package.InstalledLibraryBuildsAConsumer
           COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                   -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package
                   -DLIBDIR=${CMAKE_INSTALL_LIBDIR} "-DGENERATOR=${CMAKE_GENERATOR}"
                   -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/PackageTest.cmake)
  set_tests_properties(Package.InstalledLibraryBuildsAConsumer PROPERTIES TIMEOUT 600)
endif()

# The readers of hostile input under libFuzzer (clang, ASan + UBSan) for a fixed 20 s in all:
# the deep OpenEXR reader, the glTF checker and the JSON scene loader.
add_test(NAME DeepExrFuzz
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/fuzz-deep-exr.sh $<TARGET_FILE:deepimage>
                 ${CMAKE_BINARY_DIR}/fuzz 20 $<TARGET_FILE:deepimage_lib>)
set_tests_properties(DeepExrFuzz PROPERTIES TIMEOUT 600)

# Large deep files for measuring the reader (docs/BENCHMARKS.md); not a test.
add_executable(make_deep_exr MakeDeepExr.cpp)
target_link_libraries(make_deep_exr PRIVATE deepimage_warnings OpenEXR::OpenEXR)

# `deepimage view` (issue 22): its core without a window, and scripted runs under Xvfb.
add_executable(deepimage_viewer_tests ViewerCoreTest.cpp ViewerScriptedTest.cpp)
target_compile_definitions(deepimage_viewer_tests PRIVATE DEEPIMAGE_CLI="$<TARGET_FILE:deepimage>")
target_link_libraries(deepimage_viewer_tests PRIVATE deepimage_viewer_core deepimage_warnings
                                                     GTest::gtest_main)
add_dependencies(deepimage_viewer_tests deepimage)
gtest_discover_tests(deepimage_viewer_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 300 ENVIRONMENT DEEPIMAGE_NO_CACHE=1)
