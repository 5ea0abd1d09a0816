cmake_minimum_required(VERSION 3.25)
project(geotrack_consumer_header_only LANGUAGES CXX)
# The same program as the instances consumer, header-only: the standard policy sets are
# instantiated in its own translation unit (the library's default use).
find_package(geotrack 0.1 CONFIG REQUIRED COMPONENTS vision)
add_executable(consumer ../instances/main.cpp)
target_link_libraries(consumer PRIVATE geotrack::vision)
