cmake_minimum_required(VERSION 3.25)
project(geotrack_consumer_app LANGUAGES CXX)
# An application on the library alone: the application layer (geotrack::app) runs the whole
# extraction of a video and writes the program's files.
find_package(geotrack 0.1 CONFIG REQUIRED COMPONENTS app instances)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE geotrack::app geotrack::instances)
