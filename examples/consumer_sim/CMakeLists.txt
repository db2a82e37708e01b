# A user's project that renders its own training data: links the virtual sensor, ironbag::sim.
cmake_minimum_required(VERSION 3.24)
project(ironbag_consumer_sim LANGUAGES CXX)
find_package(ironbag 0.2 REQUIRED)
add_executable(consumer_sim main.cpp)
target_link_libraries(consumer_sim PRIVATE ironbag::sim)
