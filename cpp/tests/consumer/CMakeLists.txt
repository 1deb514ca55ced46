# A C++ user's project: find the installed core and build against it.
cmake_minimum_required(VERSION 3.18...4.5)
project(swmr_consumer LANGUAGES CXX)
find_package(swmr 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE swmr::core)
