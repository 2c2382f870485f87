# One library per part; each links only what it needs, so the dependency graph is the
# architecture: mj <- robot <- sim <- control; render depends on mj only.
add_library(cascade_io io/files.cc)
target_include_directories(cascade_io PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(cascade_io PRIVATE cascade_warnings)

add_library(cascade_mj mj/handles.cc)
target_include_directories(cascade_mj PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(cascade_mj PUBLIC mujoco::mujoco PRIVATE cascade_warnings)

add_library(cascade_robot robot/description.cc robot/robot_model.cc)
target_link_libraries(cascade_robot PUBLIC cascade_mj PRIVATE tomlplusplus::tomlplusplus cascade_warnings)
target_compile_definitions(cascade_robot PRIVATE CASCADE_SOURCE_MODELS_DIR="${CASCADE_SOURCE_MODELS_DIR}")

add_library(cascade_sim sim/terrain.cc sim/simulation.cc)
target_link_libraries(cascade_sim PUBLIC cascade_robot PRIVATE cascade_warnings)

add_library(cascade_control control/balance.cc control/pool.cc control/features.cc control/motion_policy.cc
  control/step_plan.cc control/regulator.cc control/cascade_controller.cc)
target_include_directories(cascade_control PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(cascade_control PUBLIC cascade_sim cascade_io Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt cascade_warnings)

add_subdirectory(render)

add_library(cascade_train train/reward.cc train/episode.cc train/train_config.cc train/trainer.cc)
target_link_libraries(cascade_train PUBLIC cascade_control cascade_es
  PRIVATE tomlplusplus::tomlplusplus fmt::fmt Threads::Threads cascade_warnings)
add_subdirectory(es)
