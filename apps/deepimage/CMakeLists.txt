# The plotting script of `deepimage bench --out` goes into the binary as a string literal;
# configure_file re-runs when either file changes.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/plot_bench.py PLOT_SCRIPT)
configure_file(PlotScript.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/PlotScript.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS plot_bench.py)

add_executable(deepimage main.cpp Progress.cpp CommandSupport.cpp Report.cpp LfbOptionsCli.cpp
                         RenderCommand.cpp RenderEmbree.cpp RenderGl.cpp ScenesCommand.cpp
                         SceneOverrides.cpp StatsCommand.cpp
                         BenchCommand.cpp BenchGl.cpp SortSweep.cpp
                         ${CMAKE_CURRENT_BINARY_DIR}/PlotScript.cpp InfoCommand.cpp FlattenCommand.cpp
                         MergeCommand.cpp CompareCommand.cpp CacheCommand.cpp DofCommand.cpp)
target_include_directories(deepimage PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(deepimage PRIVATE deepimage::deepimage deepimage::gl deepimage_sort
                                        deepimage_dof deepimage_warnings CLI11::CLI11
                                        nlohmann_json::nlohmann_json)
