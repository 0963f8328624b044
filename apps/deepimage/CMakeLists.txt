add_executable(deepimage main.cpp Progress.cpp CommandSupport.cpp Report.cpp LfbOptionsCli.cpp
                         RenderCommand.cpp ScenesCommand.cpp StatsCommand.cpp BenchCommand.cpp
                         InfoCommand.cpp FlattenCommand.cpp RenderGl.cpp
                         BenchGl.cpp)
target_link_libraries(deepimage PRIVATE deepimage::deepimage deepimage::gl deepimage_warnings CLI11::CLI11
                                        nlohmann_json::nlohmann_json)
