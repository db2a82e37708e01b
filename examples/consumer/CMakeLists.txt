# A user's project: finds an installed ironbag with find_package and links the core alone.
cmake_minimum_required(VERSION 3.24)
project(ironbag_consumer LANGUAGES CXX)
find_package(ironbag 0.2 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE ironbag::core)
