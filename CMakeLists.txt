cmake_minimum_required(VERSION 3.16)
# C is enabled because ParaView's HDF5 lookup needs it.
project(AWC VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(AWC_BUILD_PARAVIEW "Build the VTK modules and the ParaView plugin" ON)
option(AWC_BUILD_TESTING "Build the tests and benchmarks" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)

if(AWC_BUILD_TESTING)
  enable_testing()
endif()

add_subdirectory(codec)

if(AWC_BUILD_PARAVIEW)
  include(cmake/AWCParaView.cmake)
endif()

if(AWC_BUILD_TESTING)
  add_subdirectory(testing)
endif()
