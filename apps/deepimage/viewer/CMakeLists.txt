# `deepimage view` (issue 22). The core (settings, cameras, scripts, the frame worker) needs no
# window and always builds, for the tests; the window needs GLFW and Dear ImGui (Debian's
# libglfw3-dev and libimgui-dev, whose libimgui.a holds the GLFW and OpenGL 3 backends) and is
# built only when both are found: without them `deepimage view` says so and exits 2.
find_package(Threads REQUIRED)
add_library(deepimage_viewer_core STATIC ViewerSettings.cpp CameraRig.cpp ViewerScript.cpp
                                         FrameWorker.cpp)
target_include_directories(deepimage_viewer_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                                                        ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(deepimage_viewer_core PUBLIC deepimage::backend Threads::Threads
                                            nlohmann_json::nlohmann_json
                                            PRIVATE deepimage_warnings)

option(DEEPIMAGE_VIEWER "Build the window of `deepimage view` when GLFW and Dear ImGui are found"
       ON)
if(DEEPIMAGE_VIEWER)
  find_package(glfw3 3.3 QUIET)
  pkg_check_modules(VIEWER_IMGUI QUIET IMPORTED_TARGET imgui)
  pkg_check_modules(VIEWER_EPOXY QUIET IMPORTED_TARGET epoxy)
endif()
if(DEEPIMAGE_VIEWER AND glfw3_FOUND AND VIEWER_IMGUI_FOUND AND VIEWER_EPOXY_FOUND)
  add_library(deepimage_viewer STATIC ViewerApp.cpp ViewerPanel.cpp)
  target_link_libraries(deepimage_viewer PUBLIC deepimage_viewer_core
                                         PRIVATE glfw PkgConfig::VIEWER_IMGUI
                                                 PkgConfig::VIEWER_EPOXY ${CMAKE_DL_LIBS}
                                                 deepimage_warnings)
  message(STATUS "deepimage view: built (GLFW ${glfw3_VERSION}, Dear ImGui "
                 "${VIEWER_IMGUI_VERSION})")
elseif(NOT DEEPIMAGE_VIEWER)
  message(STATUS "deepimage view: not built (-DDEEPIMAGE_VIEWER=OFF)")
else()
  message(STATUS "deepimage view: not built (needs GLFW 3.3 and Dear ImGui: "
                 "scripts/install-deps.sh installs them)")
endif()
