cmake_minimum_required(VERSION 3.22)
project(cascade VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(CASCADE_WERROR "Treat compiler warnings as errors (CI turns it on)" OFF)
option(CASCADE_WITH_RENDER "Video and the interactive viewer (GLFW, OpenGL); OFF: a headless build that trains and evaluates" ON)
option(CASCADE_WITH_MPI "Training across the processes of an MPI job (mpirun -n K cascade train; Open MPI); OFF: one process" ON)
option(CASCADE_WITH_PYTHON "The Python module (import cascade; pybind11, Debian's Python 3)" ON)
option(CASCADE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CASCADE_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(CASCADE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (scripts/sanitize.sh)" OFF)
if(CASCADE_SANITIZE)
  # Every target, third-party code compiled here included; UB stops the program.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

add_library(cascade_warnings INTERFACE)
target_compile_options(cascade_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  -Wnon-virtual-dtor -Wconversion -Wno-sign-conversion)
# GCC 12 reports false -Wrestrict positives inside libstdc++ string code at -O3 (GCC bug 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(cascade_warnings INTERFACE -Wno-restrict)
endif()
if(CASCADE_WERROR)
  target_compile_options(cascade_warnings INTERFACE -Werror)
endif()

# Debian's mujoco config names qhull's include dir; libqhull-dev must be installed.
find_package(mujoco REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)
find_package(tomlplusplus REQUIRED)
if(CASCADE_WITH_RENDER)
  find_package(glfw3 REQUIRED)
  find_package(OpenGL REQUIRED)
endif()
find_package(Threads REQUIRED)
if(CASCADE_WITH_MPI)
  find_package(MPI COMPONENTS CXX)
  if(NOT MPI_CXX_FOUND)
    message(FATAL_ERROR "CASCADE_WITH_MPI is on but no MPI was found: install libopenmpi-dev and openmpi-bin "
                        "(scripts/setup.sh does), or configure with -DCASCADE_WITH_MPI=OFF")
  endif()
endif()

# Where the robot models live; the CLI also looks next to the binary and in $CASCADE_MODELS.
set(CASCADE_SOURCE_MODELS_DIR "${CMAKE_CURRENT_SOURCE_DIR}/models")

if(CASCADE_WITH_PYTHON)
  # The libraries go into the Python extension, a shared object.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  # Debian's interpreter (with python3-numpy and python3-pytest), not one found first on PATH.
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
endif()

add_subdirectory(src/cascade)
add_subdirectory(apps/cascade)
if(CASCADE_WITH_PYTHON)
  add_subdirectory(python)
endif()

if(CASCADE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(CASCADE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
