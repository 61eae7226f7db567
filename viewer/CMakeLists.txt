# hdmc-view: the OpenGL 3.3 viewer (GLFW, Dear ImGui from the system's libimgui-dev, GLM,
# libepoxy as the GL loader), and the PNG check its headless test uses.

find_package(PkgConfig REQUIRED)
find_package(glfw3 REQUIRED)
find_package(glm REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
# Debian's libimgui-dev: headers, the GLFW and OpenGL3 backends, all in libimgui.a (+ libstb).
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
find_path(IMGUI_BACKENDS_DIR imgui_impl_opengl3.h PATHS ${IMGUI_INCLUDE_DIRS} PATH_SUFFIXES backends REQUIRED)

# GLSL sources are embedded at build time, so the binary runs from any folder.
file(GLOB HDMC_SHADERS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/shaders/*.vert ${PROJECT_SOURCE_DIR}/shaders/*.frag)
set(HDMC_SHADERS_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/shaders_embedded.h)
add_custom_command(
  OUTPUT ${HDMC_SHADERS_HEADER}
  COMMAND ${CMAKE_COMMAND} -DSHADER_DIR=${PROJECT_SOURCE_DIR}/shaders -DOUT=${HDMC_SHADERS_HEADER}
          -P ${PROJECT_SOURCE_DIR}/shaders/embed.cmake
  DEPENDS ${HDMC_SHADERS} ${PROJECT_SOURCE_DIR}/shaders/embed.cmake
  COMMENT "Embedding shaders/*.vert, *.frag")

add_executable(hdmc-view
  main.cpp
  options.cpp
  bench.cpp
  app.cpp
  ui.cpp
  ui_readout.cpp
  ui_overlay.cpp
  ui_widgets.cpp
  renderer.cpp
  gl_loader.cpp
  decoder_thread.cpp
  encoder_thread.cpp
  loss_thread.cpp
  input.cpp
  input_stream.cpp
  ${HDMC_SHADERS_HEADER})
target_include_directories(hdmc-view PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated ${IMGUI_BACKENDS_DIR})
target_link_libraries(hdmc-view PRIVATE
  hdmc hdmc_cli_common PkgConfig::IMGUI PkgConfig::STB PkgConfig::EPOXY glfw glm::glm
  Threads::Threads ${CMAKE_DL_LIBS})
set_target_properties(hdmc-view PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# glTF input comes from the glTF layer when it is part of the build; otherwise the viewer says
# "glTF is not supported by this build" instead.
if(TARGET hdmc_gltf)
  target_sources(hdmc-view PRIVATE input_gltf.cpp)
  target_link_libraries(hdmc-view PRIVATE hdmc_gltf)
  target_compile_definitions(hdmc-view PRIVATE HDMC_VIEW_HAVE_GLTF=1)
endif()

add_executable(hdmc-png-compare png_compare.cpp)
target_link_libraries(hdmc-png-compare PRIVATE PkgConfig::STB)
set_target_properties(hdmc-png-compare PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
add_dependencies(hdmc-view hdmc-png-compare) # building the viewer builds its test's checker

# The headless test (needs xvfb-run or a display; see tests/viewer/headless_test.sh).
if(BUILD_TESTING OR HDMC_BUILD_TESTS)
  enable_testing() # the top level enables testing only after this folder is added
  add_test(NAME viewer_headless
           COMMAND ${PROJECT_SOURCE_DIR}/tests/viewer/headless_test.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(viewer_headless PROPERTIES TIMEOUT 300)
endif()
