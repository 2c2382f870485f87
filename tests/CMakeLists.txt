# GoogleTest suite. Each test program mirrors one source file; tests find the shipped
# robot models in the source tree through CASCADE_TEST_MODELS_DIR.
include(GoogleTest)
if(CASCADE_WITH_RENDER)
  add_subdirectory(render)
endif()

# cascade_gtest(<target> <label> <source> [TIMEOUT <seconds>] LIBS <libs...>)
function(cascade_gtest target label source)
  cmake_parse_arguments(ARG "" "TIMEOUT" "LIBS" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  add_executable(${target} ${source})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} GTest::gtest_main cascade_warnings)
  target_compile_definitions(${target} PRIVATE CASCADE_TEST_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
  target_compile_definitions(${target} PRIVATE CASCADE_TEST_POLICIES_DIR="${PROJECT_SOURCE_DIR}/policies")
  gtest_discover_tests(${target} TEST_PREFIX "${label}." NO_PRETTY_VALUES
                       PROPERTIES LABELS ${label} TIMEOUT ${ARG_TIMEOUT}
                       DISCOVERY_TIMEOUT 30)
endfunction()

cascade_gtest(handles_test mj mj/handles_test.cc LIBS cascade_mj)
cascade_gtest(worker_pool_test parallel parallel/worker_pool_test.cc LIBS cascade_parallel)
cascade_gtest(description_test robot robot/description_test.cc LIBS cascade_train)
cascade_gtest(robot_model_test robot robot/robot_model_test.cc LIBS cascade_robot cascade_sim cascade_rollout)
cascade_gtest(terrain_test sim sim/terrain_test.cc LIBS cascade_sim)
cascade_gtest(simulation_test sim sim/simulation_test.cc LIBS cascade_sim cascade_rollout)
cascade_gtest(balance_test control control/balance_test.cc LIBS cascade_rollout)
cascade_gtest(pool_test rollout rollout/pool_test.cc LIBS cascade_rollout cascade_io)
cascade_gtest(rollout_test rollout rollout/rollout_test.cc LIBS cascade_rollout)
cascade_gtest(bezier_test control control/bezier_test.cc LIBS cascade_control cascade_sim)
cascade_gtest(motion_policy_test control control/motion_policy_test.cc LIBS cascade_control cascade_sim)
cascade_gtest(step_plan_test control control/step_plan_test.cc LIBS cascade_control cascade_sim)
cascade_gtest(regulator_test control control/regulator_test.cc LIBS cascade_rollout)
cascade_gtest(cascade_controller_test control control/cascade_controller_test.cc LIBS cascade_control cascade_sim)
# Links the controllers without the simulation library: a controller for hardware needs no simulator.
cascade_gtest(controller_without_sim_test control control/controller_without_sim_test.cc LIBS cascade_control)
cascade_gtest(inference_header_test policy policy/inference_header_test.cc LIBS cascade_control cascade_sim)

# The inference header is dependency-free: this program includes only
# <cascade/policy_inference.h>, is compiled as C++17 (the header's promise) and links
# nothing but the C++ standard library; it loads the shipped Cassie policy.
add_executable(inference_standalone policy/inference_standalone.cc)
target_include_directories(inference_standalone PRIVATE ${PROJECT_SOURCE_DIR}/include)
# cascade_warnings carries compile options only (no libraries, no include dirs).
target_link_libraries(inference_standalone PRIVATE cascade_warnings)
set_target_properties(inference_standalone PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
add_test(NAME policy.inference_standalone
         COMMAND inference_standalone ${PROJECT_SOURCE_DIR}/policies/cassie_step_in_place.json)
set_tests_properties(policy.inference_standalone PROPERTIES LABELS policy TIMEOUT 60)
cascade_gtest(files_test io io/files_test.cc LIBS cascade_io)
cascade_gtest(html_test io io/html_test.cc LIBS cascade_io)
cascade_gtest(evolution_strategy_test es es/evolution_strategy_test.cc LIBS cascade_es)
cascade_gtest(trainer_test train train/trainer_test.cc LIBS cascade_train cascade_io)
cascade_gtest(reward_test train train/reward_test.cc LIBS cascade_train)
cascade_gtest(step_envs_test train train/step_envs_test.cc LIBS cascade_train)
cascade_gtest(episode_test train train/episode_test.cc LIBS cascade_train)
# A real (short) Rabbit training run: about 10 s on 2 cores; label `slow` so a quick pass
# can skip it with `ctest -LE slow`.
cascade_gtest(trainer_learning_test slow train/trainer_learning_test.cc TIMEOUT 300 LIBS cascade_train)

# Counts heap allocations with a replaced global operator new, so it is its own program.
cascade_gtest(no_alloc_test rollout rollout/no_alloc_test.cc LIBS cascade_train)

# CLI smoke tests: exit codes and output of the cascade binary (tests/cli/cli_test.sh).
set(cli_script ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh)
foreach(case info_cassie stand_unknown_robot stand_rabbit stand_bad_option train_help train_bad_set
             train_tiny_and_resume bench_training outputs_protected numbers_checked typo_suggests full_disk_keeps_old eval_help eval_list eval_bad_scenario eval_short
             run_disable layer_section_typo train_robot_set train_known_gait_search eval_cleans_dead_temporaries robot_from_run_folder train_copies_meshes robot_check
             bring_your_own_biped)
  add_test(NAME cli.${case} COMMAND bash ${cli_script} $<TARGET_FILE:cascade> ${case})
  set_tests_properties(cli.${case} PROPERTIES LABELS cli TIMEOUT 60
                       ENVIRONMENT "CASCADE_MODELS=${PROJECT_SOURCE_DIR}/models")
endforeach()
# It builds a pool, trains and walks a robot: ~20 s alone, over 60 s when the two cores
# are shared with a training or a second build.
set_tests_properties(cli.bring_your_own_biped PROPERTIES TIMEOUT 180)
set(cli_render_cases render_short render_bad_policy play_no_display report_quick robot_check_video)
if(NOT CASCADE_WITH_RENDER)
  set(cli_render_cases headless_refuses_video)
endif()
foreach(case report_help report_bad_args ${cli_render_cases})
  add_test(NAME cli.${case} COMMAND bash ${cli_script} $<TARGET_FILE:cascade> ${case})
  set_tests_properties(cli.${case} PROPERTIES LABELS cli TIMEOUT 60
                       ENVIRONMENT "CASCADE_MODELS=${PROJECT_SOURCE_DIR}/models")
endforeach()
# `cascade report --quick` end to end, video included: about 25 s on 2 busy cores; not
# labelled slow, so CI and `ctest -LE slow` run it. The timeout leaves room for a loaded machine.
if(CASCADE_WITH_RENDER)
  set_tests_properties(cli.report_quick PROPERTIES TIMEOUT 180)
endif()

# Robustness (tests/robustness/): hostile files generated for every file argument, and a
# training run killed (SIGKILL) at named crash points, then resumed to the same bits.
add_test(NAME robustness.hostile_inputs
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/robustness/hostile_inputs.sh $<TARGET_FILE:cascade> ${PROJECT_SOURCE_DIR})
add_test(NAME robustness.kill_and_resume
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/robustness/kill_and_resume.sh $<TARGET_FILE:cascade>)
set_tests_properties(robustness.hostile_inputs robustness.kill_and_resume PROPERTIES LABELS robustness TIMEOUT 300
                     ENVIRONMENT "CASCADE_MODELS=${PROJECT_SOURCE_DIR}/models")

# Training and the report across the ranks of an MPI job (tests/mpi/): the same bits on 3 ranks as on one,
# resumes across rank counts, a dead rank ends the job. mpirun as root needs
# --allow-run-as-root (CI runs as root); 3 ranks on 2 cores need --oversubscribe.
if(CASCADE_WITH_MPI AND MPIEXEC_EXECUTABLE)
  foreach(case same_bits search_guard resume rank_dies report report_robot_set other_commands)
    add_test(NAME mpi.${case} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/mpi_train_test.sh $<TARGET_FILE:cascade>
                                      ${MPIEXEC_EXECUTABLE} ${case})
    set_tests_properties(mpi.${case} PROPERTIES LABELS mpi TIMEOUT 120
                         ENVIRONMENT "CASCADE_MODELS=${PROJECT_SOURCE_DIR}/models")
  endforeach()
endif()

# The shipped, trained policies walk (a short real simulation each).
cascade_gtest(shipped_policy_test policy policy/shipped_policy_test.cc LIBS cascade_train)

# Evaluation: scenario files (every key, every rejection, the built-ins = scenarios/*.toml)
# and real runs of the shipped Cassie policy writing an evaluation folder.
cascade_gtest(scenario_test eval eval/scenario_test.cc LIBS cascade_eval)
target_compile_definitions(scenario_test PRIVATE CASCADE_TEST_SCENARIOS_DIR="${PROJECT_SOURCE_DIR}/scenarios")
cascade_gtest(evaluation_test eval eval/evaluation_test.cc TIMEOUT 300 LIBS cascade_eval fmt::fmt)
cascade_gtest(wire_test eval eval/wire_test.cc LIBS cascade_eval)
# The Section VI suites (batch runner, push sweep, slopes, rough, limit cycles, learning
# curve) and the report folder (self-contained HTML, report.json): tiny real runs.
cascade_gtest(suites_test eval eval/suites_test.cc TIMEOUT 300 LIBS cascade_eval fmt::fmt)
cascade_gtest(report_test eval eval/report_test.cc TIMEOUT 300 LIBS cascade_eval cascade_io fmt::fmt)

# The Python binding (python3 -m pytest): the CLI's numbers, the trainer's episode return
# through the step-level MDP, errors as exceptions, no leak over 1000 resets.
if(CASCADE_WITH_PYTHON)
  add_test(NAME python.bindings
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python.bindings PROPERTIES LABELS python TIMEOUT 300
                       ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;CASCADE_CLI=$<TARGET_FILE:cascade>;CASCADE_ROOT=${PROJECT_SOURCE_DIR};CASCADE_MODELS=${PROJECT_SOURCE_DIR}/models")
  add_dependencies(cascade _cascade)
endif()
