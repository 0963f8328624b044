# The backend seam (include/deepimage/Backend.h): the CPU, GL and Embree backends behind one
# interface and the registry the CLI looks --backend names up in. Embree is in it only when built.
add_library(deepimage_backend STATIC Backend.cpp BackendRegistry.cpp CpuBackend.cpp GlBackend.cpp)
add_library(deepimage::backend ALIAS deepimage_backend)
set_target_properties(deepimage_backend PROPERTIES EXPORT_NAME backend)
# The public include folder comes with deepimage_lib.
target_include_directories(deepimage_backend PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(deepimage_backend PUBLIC deepimage_lib deepimage_gl
                                        PRIVATE $<BUILD_INTERFACE:deepimage_warnings>)
if(TARGET deepimage_embree)
  target_sources(deepimage_backend PRIVATE EmbreeBackend.cpp)
  target_link_libraries(deepimage_backend PUBLIC deepimage_embree)
  target_compile_definitions(deepimage_backend PRIVATE DEEPIMAGE_HAVE_EMBREE=1)
else()
  target_compile_definitions(deepimage_backend PRIVATE DEEPIMAGE_HAVE_EMBREE=0)
endif()
