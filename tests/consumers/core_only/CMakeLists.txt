cmake_minimum_required(VERSION 3.25)
project(geotrack_consumer_core_only LANGUAGES CXX)
# geotrack's core component needs Eigen alone: the other dependencies are made unfindable, so this
# configures only if `COMPONENTS core` looks for none of them.
set(CMAKE_DISABLE_FIND_PACKAGE_OpenCV TRUE)
set(CMAKE_DISABLE_FIND_PACKAGE_PkgConfig TRUE)
set(CMAKE_DISABLE_FIND_PACKAGE_GeographicLib TRUE)
find_package(geotrack 0.1 CONFIG REQUIRED COMPONENTS core)
if(TARGET geotrack::vision OR TARGET geotrack::geotrack)
  message(FATAL_ERROR "COMPONENTS core loaded other components")
endif()
add_executable(consumer ../find_package/main.cpp)
target_link_libraries(consumer PRIVATE geotrack::core)
