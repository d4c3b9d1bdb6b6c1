# awc_simulate: time-series surface meshes from a real physics engine (Bullet's
# soft-body solver), written as .pvd series for codec tests and benchmarks.
# Scenes: cloth on a sphere, flag in wind, pressurized ball, cloth tearing;
# see README.md.
#
# Built only when Bullet is found (Debian: libbullet-dev) and VTK from
# ParaView is available.  Also configurable on its own, for work on the
# generator alone:  cmake -S testing/simulation -B /tmp/sim-build

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  cmake_minimum_required(VERSION 3.16)
  project(AWCSimulation LANGUAGES C CXX)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
  enable_testing()
endif()

# The generator writes VTK XML, so it needs ParaView's VTK; a build that has
# switched the ParaView side off gets no generator.
if(DEFINED AWC_BUILD_PARAVIEW AND NOT AWC_BUILD_PARAVIEW)
  message(STATUS "awc_simulate: not built (AWC_BUILD_PARAVIEW is OFF; it needs ParaView's VTK)")
  return()
endif()

# --- Bullet -----------------------------------------------------------------
# pkg-config first: Debian's BulletConfig.cmake gives include and library
# directories relative to nothing ("include/bullet"), which only works from
# /usr as the current directory.  FindBullet (CMake's module) as a fallback.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(AWC_BULLET QUIET IMPORTED_TARGET bullet)
endif()
if(AWC_BULLET_FOUND)
  set(awc_bullet_target PkgConfig::AWC_BULLET)
  set(awc_bullet_version "${AWC_BULLET_VERSION}")
else()
  find_package(Bullet MODULE QUIET COMPONENTS BulletSoftBody)
  if(BULLET_FOUND AND BULLET_SOFTBODY_LIBRARY)
    add_library(awc_bullet INTERFACE)
    target_include_directories(awc_bullet SYSTEM INTERFACE ${BULLET_INCLUDE_DIRS})
    # Order matters for static Bullet: soft body first, LinearMath last.
    target_link_libraries(awc_bullet INTERFACE
      ${BULLET_SOFTBODY_LIBRARY} ${BULLET_DYNAMICS_LIBRARY}
      ${BULLET_COLLISION_LIBRARY} ${BULLET_MATH_LIBRARY})
    set(awc_bullet_target awc_bullet)
    set(awc_bullet_version "(FindBullet)")
  endif()
endif()
if(NOT awc_bullet_target)
  message(STATUS "awc_simulate: not built (Bullet not found; Debian: apt-get install libbullet-dev)")
  return()
endif()

# --- VTK from ParaView ------------------------------------------------------
# The top-level build has found ParaView already when AWC_BUILD_PARAVIEW is on.
if(NOT TARGET VTK::IOXML)
  find_package(ParaView REQUIRED)
endif()
foreach(awc_vtk_target IN ITEMS VTK::IOXML VTK::IOCore VTK::CommonCore VTK::CommonDataModel)
  if(NOT TARGET ${awc_vtk_target})
    message(FATAL_ERROR "awc_simulate: ParaView's VTK lacks ${awc_vtk_target}")
  endif()
endforeach()

message(STATUS "awc_simulate: Bullet ${awc_bullet_version}")

add_executable(awc_simulate
  awc_simulate.cxx
  Scenes.cxx
  Scenes.h
  SeriesWriter.cxx
  SeriesWriter.h
  SoftBodyFields.cxx
  SoftBodyFields.h
  Tearing.cxx
  Tearing.h
  TearScene.cxx
  # The command line's progress line, shared with `awc encode` / `decode`.
  ${CMAKE_CURRENT_SOURCE_DIR}/../../tools/awc/Progress.cxx)
target_include_directories(awc_simulate PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../tools/awc)
target_compile_options(awc_simulate PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)
target_link_libraries(awc_simulate
  PRIVATE
    ${awc_bullet_target}
    VTK::IOXML
    VTK::IOCore
    VTK::CommonCore
    VTK::CommonDataModel)
# The tests find the program in the build tree; it is a development tool and
# is not installed.
set_target_properties(awc_simulate PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")

# --- Tests --------------------------------------------------------------------
# Each test runs a small scene into its own folder under the build tree, then
# check_scene.py (pvbatch) reads the series back and checks it physically.
find_program(AWC_PVBATCH_EXECUTABLE
  NAMES pvbatch
  HINTS "${ParaView_PREFIX_PATH}/bin"
  DOC "pvbatch used by the AWC tests")
if(NOT AWC_PVBATCH_EXECUTABLE)
  message(STATUS "awc_simulate: tests not added (pvbatch not found; Debian: python3-paraview)")
  return()
endif()

# awc_add_simulation_test(NAME SCENE RESOLUTION FRAMES DT): awc_simulate with
# those options, check_scene.py told the same values to check against.
function(awc_add_simulation_test name scene resolution frames dt)
  add_test(NAME "simulation.${name}"
    COMMAND "${CMAKE_COMMAND}"
      "-DSIMULATE=$<TARGET_FILE:awc_simulate>"
      "-DPVBATCH=${AWC_PVBATCH_EXECUTABLE}"
      "-DCHECK=${CMAKE_CURRENT_SOURCE_DIR}/check_scene.py"
      "-DSCENE=${scene}"
      "-DRESOLUTION=${resolution}"
      "-DFRAMES=${frames}"
      "-DDT=${dt}"
      "-DOUT=${CMAKE_CURRENT_BINARY_DIR}/test-output/${name}"
      -P "${CMAKE_CURRENT_SOURCE_DIR}/RunSimulationTest.cmake")
  set_tests_properties("simulation.${name}" PROPERTIES
    LABELS "simulation"
    TIMEOUT 180)
endfunction()

# Small scenes at 50 frames/s (a --dt other than the default), long enough
# for the cloth to reach the ground and the ball to bounce once.
awc_add_simulation_test(cloth_small cloth 24 40 0.02)
awc_add_simulation_test(flag_small  flag  24 50 0.02)
awc_add_simulation_test(ball_small  ball  300 50 0.02)
# The tear's mesh changes: 1.6 s, long enough for three cuts at 24 x 24.
awc_add_simulation_test(tear_small  tear  24 80 0.02)

# awc_add_determinism_test(NAME SCENE RESOLUTION FRAMES DT): the same scene
# twice, byte-identical output (fixed steps, no randomness).
function(awc_add_determinism_test name scene resolution frames dt)
  add_test(NAME "simulation.${name}"
    COMMAND "${CMAKE_COMMAND}"
      "-DSIMULATE=$<TARGET_FILE:awc_simulate>"
      "-DOUT=${CMAKE_CURRENT_BINARY_DIR}/test-output/${name}"
      "-DSCENE=${scene}"
      "-DRESOLUTION=${resolution}"
      "-DFRAMES=${frames}"
      "-DDT=${dt}"
      -P "${CMAKE_CURRENT_SOURCE_DIR}/RunDeterminismTest.cmake")
  set_tests_properties("simulation.${name}" PROPERTIES
    LABELS "simulation"
    TIMEOUT 120)
endfunction()
awc_add_determinism_test(deterministic cloth 16 12 default)
# A tear run whose mesh changes (at frame 34): the cuts are deterministic too.
awc_add_determinism_test(deterministic_tear tear 24 40 0.02)
