# The recorder needs an X server for its hidden GLFW window; xvfb-run gives
# each run a private virtual display, so the test never depends on (or is
# skipped for lack of) a real one.
add_executable(video_recorder_test video_recorder_test.cc)
target_link_libraries(video_recorder_test
  PRIVATE cascade_render GTest::gtest_main cascade_warnings)
add_test(NAME render.video_recorder
  COMMAND xvfb-run -a -s "-screen 0 1280x1024x24"
          $<TARGET_FILE:video_recorder_test>)
set_tests_properties(render.video_recorder PROPERTIES TIMEOUT 120)

# Runs without xvfb-run on purpose: the tests clear DISPLAY themselves and
# check that EnsureDisplay() starts xvfb-run (or reports that it cannot).
add_executable(display_test display_test.cc)
target_link_libraries(display_test
  PRIVATE cascade_render GTest::gtest_main cascade_warnings)
add_test(NAME render.display COMMAND display_test)
set_tests_properties(render.display PROPERTIES TIMEOUT 60)
