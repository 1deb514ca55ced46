# A C++ user's project: find the installed core and build against it.
cmake_minimum_required(VERSION 3.18...4.5)
project(swmr_consumer LANGUAGES CXX)
find_package(swmr 0.1 REQUIRED)
# The core's floating-point flags and pymath's CPython switches are its own (PRIVATE): the
# imported target passes no compile option or definition to its users.
foreach(property INTERFACE_COMPILE_OPTIONS INTERFACE_COMPILE_DEFINITIONS)
  get_target_property(value swmr::core ${property})
  if(value)
    message(FATAL_ERROR "swmr::core gives its users ${property} ${value}")
  endif()
endforeach()
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE swmr::core)
