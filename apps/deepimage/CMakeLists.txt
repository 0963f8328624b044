add_executable(deepimage main.cpp Progress.cpp CommandSupport.cpp Report.cpp LfbOptionsCli.cpp
                         RenderCommand.cpp RenderEmbree.cpp ScenesCommand.cpp StatsCommand.cpp
                         BenchCommand.cpp InfoCommand.cpp FlattenCommand.cpp)
target_link_libraries(deepimage PRIVATE deepimage::deepimage deepimage_warnings CLI11::CLI11
                                        nlohmann_json::nlohmann_json)
