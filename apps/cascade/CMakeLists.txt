add_executable(cascade main.cc commands_robot.cc commands_bench.cc commands_run.cc commands_train.cc commands_eval.cc
  commands_report.cc commands_watch.cc commands_play.cc)
target_link_libraries(cascade PRIVATE cascade_control cascade_train cascade_parallel cascade_eval cascade_render CLI11::CLI11 fmt::fmt
  tomlplusplus::tomlplusplus cascade_warnings)
if(CASCADE_WITH_RENDER)
  # `cascade play` opens its own GLFW window.
  target_link_libraries(cascade PRIVATE glfw OpenGL::GL)
  target_compile_definitions(cascade PRIVATE CASCADE_WITH_RENDER=1)
endif()
target_compile_definitions(cascade PRIVATE CASCADE_VERSION="${PROJECT_VERSION}")
install(TARGETS cascade RUNTIME DESTINATION bin)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/models/ DESTINATION share/cascade/models)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenarios/ DESTINATION share/cascade/scenarios)
