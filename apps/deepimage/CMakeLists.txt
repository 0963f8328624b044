# The plotting script of `deepimage bench --out` goes into the binary as a string literal;
# configure_file re-runs when either file changes.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/plot_bench.py PLOT_SCRIPT)
configure_file(PlotScript.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/PlotScript.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS plot_bench.py)

# Every command is a NameCommand.cpp listed in Commands.h's table: the glob picks the files up
# (CONFIGURE_DEPENDS: a new one re-runs the configure), so a new command is its file and its
# table line.
file(GLOB command_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*Command.cpp)
add_executable(deepimage main.cpp Progress.cpp CommandSupport.cpp Report.cpp LfbOptionsCli.cpp
                         SceneOverrides.cpp BenchMeasure.cpp BenchFormat.cpp SortSweep.cpp
                         BenchPeers.cpp BenchDofTable.cpp BenchApproxTable.cpp
                         ${CMAKE_CURRENT_BINARY_DIR}/PlotScript.cpp ${command_sources})
target_include_directories(deepimage PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(deepimage PRIVATE deepimage::backend deepimage_sort deepimage_sampling
                                        deepimage_dof deepimage_mipmap
                                        deepimage_warnings CLI11::CLI11 nlohmann_json::nlohmann_json)

# `deepimage view`: its window only where GLFW and Dear ImGui are found (viewer/CMakeLists.txt).
add_subdirectory(viewer)
target_link_libraries(deepimage PRIVATE deepimage_viewer_core)
if(TARGET deepimage_viewer)
  target_link_libraries(deepimage PRIVATE deepimage_viewer)
  target_compile_definitions(deepimage PRIVATE DEEPIMAGE_HAVE_VIEWER=1)
else()
  target_compile_definitions(deepimage PRIVATE DEEPIMAGE_HAVE_VIEWER=0)
endif()

# `dof --method reference` ray-traces with the Embree peer when it is built.
if(TARGET deepimage_embree)
  target_compile_definitions(deepimage PRIVATE DEEPIMAGE_HAVE_EMBREE=1)
else()
  target_compile_definitions(deepimage PRIVATE DEEPIMAGE_HAVE_EMBREE=0)
endif()
