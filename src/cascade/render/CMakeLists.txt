# Offscreen video recording (hidden GLFW window + MuJoCo offscreen buffer +
# ffmpeg) and the xvfb-run re-exec helper. Needs ffmpeg and, on headless
# hosts, xvfb-run at run time; neither is needed to build. With
# CASCADE_WITH_RENDER=OFF the same interface is built without GLFW/OpenGL and
# refuses every recording with one line.
if(CASCADE_WITH_RENDER)
  add_library(cascade_render video_recorder.cc display.cc)
else()
  add_library(cascade_render headless.cc)
endif()
target_include_directories(cascade_render PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_compile_features(cascade_render PUBLIC cxx_std_20)
# mujoco is PUBLIC because video_recorder.h exposes mjModel/mjData; GLFW and
# GL stay private (the header only forward-declares GLFWwindow).
target_link_libraries(cascade_render PUBLIC mujoco::mujoco PRIVATE cascade_warnings)
if(CASCADE_WITH_RENDER)
  target_link_libraries(cascade_render PRIVATE glfw OpenGL::GL)
endif()
