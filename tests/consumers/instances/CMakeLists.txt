cmake_minimum_required(VERSION 3.25)
project(geotrack_consumer_instances LANGUAGES CXX)
# An application that links the compiled standard policies (geotrack::instances): its own
# translation units do not instantiate them (GEOTRACK_INSTANCES turns the extern templates on).
find_package(geotrack 0.1 CONFIG REQUIRED COMPONENTS instances)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE geotrack::instances)
target_compile_definitions(consumer PRIVATE GEOTRACK_EXPECT_INSTANCES)
