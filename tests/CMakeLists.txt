# GoogleTest suite. Each test program mirrors one source file; tests find the shipped
# robot models in the source tree through CASCADE_TEST_MODELS_DIR.
include(GoogleTest)
add_subdirectory(render)

# cascade_gtest(<target> <label> <source> LIBS <libs...>)
function(cascade_gtest target label source)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${target} ${source})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} GTest::gtest_main cascade_warnings)
  target_compile_definitions(${target} PRIVATE CASCADE_TEST_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
  gtest_discover_tests(${target} TEST_PREFIX "${label}." NO_PRETTY_VALUES
                       PROPERTIES LABELS ${label} TIMEOUT 120
                       DISCOVERY_TIMEOUT 30)
endfunction()

cascade_gtest(handles_test mj mj/handles_test.cc LIBS cascade_mj)
cascade_gtest(description_test robot robot/description_test.cc LIBS cascade_robot cascade_io)
cascade_gtest(robot_model_test robot robot/robot_model_test.cc LIBS cascade_robot cascade_sim cascade_control)
cascade_gtest(terrain_test sim sim/terrain_test.cc LIBS cascade_sim)
cascade_gtest(simulation_test sim sim/simulation_test.cc LIBS cascade_sim cascade_control)
cascade_gtest(balance_test control control/balance_test.cc LIBS cascade_control)
cascade_gtest(pool_test control control/pool_test.cc LIBS cascade_control cascade_io)
cascade_gtest(files_test io io/files_test.cc LIBS cascade_io)

# Counts heap allocations with a replaced global operator new, so it is its own program.
cascade_gtest(no_alloc_test control control/no_alloc_test.cc LIBS cascade_control)

# CLI smoke tests: exit codes and output of the cascade binary (tests/cli/cli_test.sh).
set(cli_script ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh)
foreach(case info_cassie stand_unknown_robot stand_rabbit stand_bad_option)
  add_test(NAME cli.${case} COMMAND bash ${cli_script} $<TARGET_FILE:cascade> ${case})
  set_tests_properties(cli.${case} PROPERTIES LABELS cli TIMEOUT 60
                       ENVIRONMENT "CASCADE_MODELS=${PROJECT_SOURCE_DIR}/models")
endforeach()
