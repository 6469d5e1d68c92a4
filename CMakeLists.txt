cmake_minimum_required(VERSION 3.25)
project(coopmanip
  VERSION 0.1.0
  DESCRIPTION "Cooperative manipulation: grasp analysis, augmented object model, cooperative control"
  LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(COOPMANIP_BUILD_APPS "Build the coopmanip command line" ON)
option(COOPMANIP_BUILD_TESTS "Build the tests" ON)
option(COOPMANIP_BUILD_BENCH "Build the benchmarks" ON)
option(COOPMANIP_BUILD_EXAMPLES "Build the examples" ON)
option(COOPMANIP_BUILD_FUZZ "Build the libFuzzer targets (clang; tests/fuzz)" OFF)
option(COOPMANIP_BUILD_PYTHON "Build the Python module (pybind11; python/)" ON)
# Debian's Python, whose numpy, pandas and Dask the module is tested with (not another python3 on the PATH).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()

# Everything we build lands in build/bin so the README's paths hold for every generator.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(mujoco 2.2 REQUIRED)

# --- The library core: Eigen and MuJoCo only. ------------------------------------------------------------------
add_library(coopmanip
  src/grasp/grasp_error.cpp
  src/grasp/grasp_layout.cpp
  src/grasp/grasp_matrix.cpp
  src/grasp/mobility.cpp
  src/grasp/truss_diagnosis.cpp
  src/model/mjcf_loading.cpp
  src/model/robot_model.cpp
  src/model/recursive_dynamics.cpp
  src/model/augmented_object.cpp
  src/model/inverse_kinematics.cpp
  src/control/trajectory.cpp
  src/control/pose_path.cpp
  src/control/cooperative_controller.cpp
  src/control/schemes.cpp
  src/control/internal_forces.cpp
  src/control/wrist_sensing.cpp
  src/control/safety_monitor.cpp
  src/control/task.cpp
  src/sim/cameras.cpp
  src/sim/cell.cpp
  src/sim/world_build.cpp
  src/sim/world_errors.cpp
  src/sim/world_step.cpp
  src/sim/grasp_sums.cpp
  src/sim/stick.cpp
  src/sim/wrist_sensor.cpp
  src/sim/pose_collisions.cpp
  src/sim/feasibility.cpp
  src/sim/closed_loop.cpp
  src/run/run.cpp
  src/run/session.cpp)
add_library(coopmanip::coopmanip ALIAS coopmanip)
target_compile_features(coopmanip PUBLIC cxx_std_20)
target_include_directories(coopmanip
  PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE
    ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(coopmanip PUBLIC Eigen3::Eigen mujoco::mujoco)
target_compile_options(coopmanip PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>)
set_target_properties(coopmanip PROPERTIES POSITION_INDEPENDENT_CODE ON VERSION ${PROJECT_VERSION})

# --- Front-end layers (YAML in, text/JSON out): never linked into the core. ----------------------------------
if(COOPMANIP_BUILD_APPS OR COOPMANIP_BUILD_TESTS OR COOPMANIP_BUILD_FUZZ)
  find_package(yaml-cpp REQUIRED)
  find_package(nlohmann_json 3.10 REQUIRED)
  find_package(tinyxml2 REQUIRED)  # composing the world's MJCF from the arms' files
  find_package(urdfdom REQUIRED)   # arms from URDF (io/urdf_arm.hpp)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5-serial)  # run.log_format: hdf5 (io/log_hdf5.cpp; Debian's serial HDF5)
  add_library(coopmanip_io STATIC
    src/io/cell_poses.cpp
    src/io/cell_scene.cpp
    src/io/feasibility_report.cpp
    src/io/grasp_problem.cpp
    src/io/grasp_report.cpp
    src/io/input_error.cpp
    src/io/live_channel.cpp
    src/io/live_link.cpp
    src/io/live_command.cpp
    src/io/live_setting.cpp
    src/io/log_hdf5.cpp
    src/io/plots.cpp
    src/io/pose_samples_file.cpp
    src/io/run_log.cpp
    src/io/run_record.cpp
    src/io/run_summary.cpp
    src/io/task_summary.cpp
    src/io/scenario.cpp
    src/io/signal_schema.cpp
    src/io/study.cpp
    src/io/study_run.cpp
    src/io/urdf_arm.cpp)
  target_include_directories(coopmanip_io PUBLIC ${PROJECT_SOURCE_DIR}/src)
  find_package(Threads REQUIRED)
  find_package(Boost 1.81 REQUIRED)  # lockfree queues (live_channel), Beast (src/web)
  target_link_libraries(coopmanip_io PUBLIC coopmanip::coopmanip yaml-cpp nlohmann_json::nlohmann_json Boost::headers
    Threads::Threads PRIVATE tinyxml2::tinyxml2 urdfdom::urdfdom_model PkgConfig::HDF5)
  target_compile_options(coopmanip_io PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
  set_target_properties(coopmanip_io PROPERTIES POSITION_INDEPENDENT_CODE ON)  # linked into the Python module
endif()

# Offscreen rendering and video (EGL, ffmpeg): a front end like the others, never linked into the core.
if(COOPMANIP_BUILD_APPS OR COOPMANIP_BUILD_TESTS)
  find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
  add_library(coopmanip_video STATIC
    src/video/offscreen_renderer.cpp
    src/video/video_recorder.cpp)
  target_include_directories(coopmanip_video PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(coopmanip_video PUBLIC coopmanip OpenGL::EGL OpenGL::OpenGL Threads::Threads)
  target_compile_options(coopmanip_video PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
endif()

# The live page's server (Boost.Beast, headers only) and the page itself (web/, files from npm): a front end.
if(COOPMANIP_BUILD_APPS OR COOPMANIP_BUILD_TESTS)
  add_library(coopmanip_web STATIC
    src/web/scene_description.cpp
    src/web/web_server.cpp)
  target_include_directories(coopmanip_web PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(coopmanip_web PUBLIC coopmanip_io Boost::headers Threads::Threads)
  target_compile_definitions(coopmanip_web PUBLIC BOOST_ASIO_NO_DEPRECATED)
  target_compile_options(coopmanip_web PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
  add_subdirectory(web ${PROJECT_BINARY_DIR}/web-cmake)
endif()

# The Redis bridge (hiredis): a front end like the others.
if(COOPMANIP_BUILD_APPS OR COOPMANIP_BUILD_TESTS OR COOPMANIP_BUILD_FUZZ)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(HIREDIS REQUIRED IMPORTED_TARGET hiredis)
  add_library(coopmanip_redis STATIC
    src/redis/redis_client.cpp
    src/redis/redis_bridge.cpp
    src/redis/remote_link.cpp
    src/redis/kept_connection.cpp
    src/redis/remote_torques.cpp
    src/redis/remote_controller.cpp)
  target_include_directories(coopmanip_redis PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(coopmanip_redis PUBLIC coopmanip_io PkgConfig::HIREDIS Threads::Threads)
  target_compile_options(coopmanip_redis PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
endif()

if(COOPMANIP_BUILD_APPS)
  find_package(CLI11 2.1 REQUIRED)
  add_executable(coopmanip_app
    apps/coopmanip/main.cpp
    apps/coopmanip/batch_command.cpp
    apps/coopmanip/check_command.cpp
    apps/coopmanip/data_dir.cpp
    apps/coopmanip/grasp_command.cpp
    apps/coopmanip/plot_command.cpp
    apps/coopmanip/remote_commands.cpp
    apps/coopmanip/run_command.cpp
    apps/coopmanip/run_report.cpp
    apps/coopmanip/scene_command.cpp)
  set_target_properties(coopmanip_app PROPERTIES OUTPUT_NAME coopmanip)
  target_link_libraries(coopmanip_app PRIVATE coopmanip_io coopmanip_video coopmanip_web coopmanip_redis CLI11::CLI11)
  add_dependencies(coopmanip_app coopmanip_page)
  target_compile_definitions(coopmanip_app PRIVATE COOPMANIP_VERSION="${PROJECT_VERSION}"
    COOPMANIP_SOURCE_DIR="${PROJECT_SOURCE_DIR}" COOPMANIP_WEB_BUILD_DIR="${PROJECT_BINARY_DIR}/web")
  target_compile_options(coopmanip_app PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
  install(TARGETS coopmanip_app RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY models scenarios DESTINATION ${CMAKE_INSTALL_DATADIR}/coopmanip)
  install(DIRECTORY ${PROJECT_BINARY_DIR}/web DESTINATION ${CMAKE_INSTALL_DATADIR}/coopmanip)
endif()

if(COOPMANIP_BUILD_PYTHON AND TARGET coopmanip_io)
  add_subdirectory(python)
endif()

if(COOPMANIP_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

if(COOPMANIP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(COOPMANIP_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(COOPMANIP_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# --- Install and the exported package config (find_package(coopmanip)). --------------------------------------
install(TARGETS coopmanip EXPORT coopmanipTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/coopmanip DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT coopmanipTargets
  NAMESPACE coopmanip::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/coopmanip)
configure_package_config_file(cmake/coopmanipConfig.cmake.in
  ${PROJECT_BINARY_DIR}/coopmanipConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/coopmanip)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/coopmanipConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES
  ${PROJECT_BINARY_DIR}/coopmanipConfig.cmake
  ${PROJECT_BINARY_DIR}/coopmanipConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/coopmanip)
