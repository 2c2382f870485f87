# One library per part; each links only what it needs, so the dependency graph is the
# architecture: mj <- robot <- control <- sim <- rollout <- train, eval; render depends on mj only.
# (sim needs only control's Measurements header: the simulator plays the robot's sensors.)
add_library(cascade_io io/files.cc io/plot.cc io/html.cc io/toml_document.cc)
target_include_directories(cascade_io PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(cascade_io PRIVATE tomlplusplus::tomlplusplus cascade_warnings)

add_library(cascade_mj mj/handles.cc)
target_include_directories(cascade_mj PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(cascade_mj PUBLIC mujoco::mujoco PRIVATE cascade_warnings)

add_library(cascade_robot robot/description.cc robot/robot_model.cc)
target_link_libraries(cascade_robot PUBLIC cascade_mj cascade_io PRIVATE tomlplusplus::tomlplusplus cascade_warnings)
target_compile_definitions(cascade_robot PRIVATE CASCADE_SOURCE_MODELS_DIR="${CASCADE_SOURCE_MODELS_DIR}")

add_library(cascade_sim sim/terrain.cc sim/simulation.cc)
target_link_libraries(cascade_sim PUBLIC cascade_robot PRIVATE fmt::fmt cascade_warnings)

add_library(cascade_control control/balance.cc control/features.cc control/motion_policy.cc
  control/step_plan.cc control/regulator.cc control/cascade_controller.cc
  control/gait_statistics.cc)
target_include_directories(cascade_control PUBLIC ${PROJECT_SOURCE_DIR}/include)
# The controllers need no simulation (a hardware build links control without sim); the
# simulation fills control's Measurements (a header of plain data, control/measurements.h).
target_link_libraries(cascade_control PUBLIC cascade_robot cascade_io Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE tomlplusplus::tomlplusplus fmt::fmt cascade_warnings)

# The one control loop (measure -> control -> step) with its observers and terminators.
add_library(cascade_rollout rollout/rollout.cc rollout/pool.cc)
target_link_libraries(cascade_rollout PUBLIC cascade_control cascade_sim PRIVATE fmt::fmt cascade_warnings)

add_subdirectory(render)

add_library(cascade_train train/reward.cc train/episode.cc train/train_config.cc train/rollout_workers.cc train/trainer.cc
  train/step_envs.cc)
target_link_libraries(cascade_train PUBLIC cascade_rollout cascade_es
  PRIVATE cascade_parallel tomlplusplus::tomlplusplus fmt::fmt cascade_warnings)
add_subdirectory(es)

# Evaluation: scenarios (data) and running them. The built-in scenarios are the shipped
# scenarios/*.toml files, compiled in: adding a file there adds a built-in.
file(GLOB cascade_scenario_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/*.toml)
set(CASCADE_BUILTIN_SCENARIOS "")
foreach(file ${cascade_scenario_files})
  get_filename_component(stem ${file} NAME_WLE)
  file(READ ${file} text)
  string(FIND "${text}" ")cascade_scenario\"" clash)
  if(NOT clash EQUAL -1)
    message(FATAL_ERROR "${file}: contains the raw string delimiter )cascade_scenario\"")
  endif()
  string(APPEND CASCADE_BUILTIN_SCENARIOS "      {\"${stem}\", R\"cascade_scenario(${text})cascade_scenario\"},\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${file})
endforeach()
configure_file(eval/builtin_scenarios.cc.in ${CMAKE_CURRENT_BINARY_DIR}/eval/builtin_scenarios.cc @ONLY)

# The suites of Section VI run their sweeps on a thread pool; the report writes them out.
# One thread pool for the trainer's rollouts and the report's runs.
# Beyond one machine: the processes of an MPI job (parallel/cluster.h).
add_library(cascade_parallel parallel/worker_pool.cc parallel/cluster.cc)
target_include_directories(cascade_parallel PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(cascade_parallel PUBLIC Threads::Threads PRIVATE cascade_warnings)
if(CASCADE_WITH_MPI)
  target_link_libraries(cascade_parallel PRIVATE MPI::MPI_CXX)
  target_compile_definitions(cascade_parallel PRIVATE CASCADE_WITH_MPI=1)
endif()

# One file pair per report suite under eval/suites/; eval/suites/registry.cc lists them.
add_library(cascade_eval eval/scenario.cc eval/evaluation.cc eval/batch.cc eval/wire.cc eval/suite.cc eval/report.cc
  eval/suites/checks.cc eval/suites/terrain.cc eval/suites/speed_tracking.cc eval/suites/limit_cycle.cc
  eval/suites/push_recovery.cc eval/suites/slopes.cc eval/suites/rough_terrain.cc eval/suites/command_grid.cc
  eval/suites/learning_curve.cc eval/suites/registry.cc
  ${CMAKE_CURRENT_BINARY_DIR}/eval/builtin_scenarios.cc)
target_link_libraries(cascade_eval PUBLIC cascade_rollout
  PRIVATE cascade_parallel tomlplusplus::tomlplusplus fmt::fmt cascade_warnings)
