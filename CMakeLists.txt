cmake_minimum_required(VERSION 3.25)
project(rovernav VERSION 0.1.0 LANGUAGES C CXX)

# rovernav: a planetary-rover simulator with its navigation system embedded in it.
# Layering (one way): tools -> {sim, perception -> nav}. See ../shared/ARCHITECTURE.md.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ROVER_WITH_OSMESA "Build the OSMesa camera renderer" ON)
option(ROVER_WITH_CURL "Build the VLM client over libcurl" ON)
option(ROVER_BUILD_TESTS "Build the doctest suites" ON)

add_compile_options(-Wall -Wextra -Wpedantic)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)
find_package(Bullet REQUIRED)
find_package(octomap REQUIRED)
find_package(OpenCV REQUIRED core imgproc imgcodecs ml)
find_package(GDAL REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
if(ROVER_WITH_OSMESA)
  pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
endif()
if(ROVER_WITH_CURL)
  find_package(CURL REQUIRED)
endif()

# The repository root is the include root: #include "nav/astar.h".
set(ROVER_SOURCE_ROOT ${CMAKE_CURRENT_SOURCE_DIR})
set(ROVER_ASSETS_DIR ${CMAKE_CURRENT_SOURCE_DIR}/assets)

add_subdirectory(nav)
add_subdirectory(sim)
add_subdirectory(perception)
add_subdirectory(tools)

if(ROVER_BUILD_TESTS)
  find_package(doctest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
