# The OpenGL 4.5 backend: headless EGL, libepoxy for function loading, shaders embedded at
# build time from src/gl/shaders.
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)

set(DEEPIMAGE_GL_SHADERS
    GlShared.h
    common.glsl
    srgb.glsl
    dispatch.glsl
    lfb.glsl
    shading.glsl
    octahedral.glsl
    composite.glsl
    capture.vert
    capture.geom
    capture.frag
    fullscreen.vert
    bma_mask.frag
    resolve.glsl
    resolve.frag
    resolve.comp
    bma_bin.comp
    count_summary.comp
    prefix_sum.comp
    block_max.comp
    lfb_export.comp
    presort_offsets.comp
    presort_templates.comp)
set(shader_paths "")
foreach(name IN LISTS DEEPIMAGE_GL_SHADERS)
  list(APPEND shader_paths ${CMAKE_CURRENT_SOURCE_DIR}/shaders/${name})
endforeach()
set(embedded ${CMAKE_CURRENT_BINARY_DIR}/EmbeddedShaders.cpp)
add_custom_command(
  OUTPUT ${embedded}
  COMMAND ${CMAKE_COMMAND} -DOUT=${embedded} -DDIR=${CMAKE_CURRENT_SOURCE_DIR}/shaders
          "-DFILES=${DEEPIMAGE_GL_SHADERS}" -P ${CMAKE_CURRENT_SOURCE_DIR}/EmbedShaders.cmake
  DEPENDS ${shader_paths} ${CMAKE_CURRENT_SOURCE_DIR}/EmbedShaders.cmake
  COMMENT "Embedding GLSL shaders"
  VERBATIM)

add_library(
  deepimage_gl STATIC
  EglContext.cpp
  ShaderLibrary.cpp
  ProgramCache.cpp
  RegisterSortGenerator.cpp
  StageTimer.cpp
  GpuScene.cpp
  GlPrograms.cpp
  LfbTables.cpp
  GpuScan.cpp
  GpuCountSummary.cpp
  Capture.cpp
  Resolve.cpp
  Presort.cpp
  ResolveFragmentBase.cpp
  ResolveFragmentBma.cpp
  ResolveComputeBase.cpp
  ResolveComputeBma.cpp
  GlRenderer.cpp
  ${embedded})
add_library(deepimage::gl ALIAS deepimage_gl)
set_target_properties(deepimage_gl PROPERTIES EXPORT_NAME gl)
target_include_directories(deepimage_gl PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                               $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                           PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(deepimage_gl PUBLIC deepimage_lib
                                   PRIVATE $<BUILD_INTERFACE:deepimage_warnings> PkgConfig::EPOXY)
