# swmr's compiled core: a C++17 library (swmr::core, installable with find_package(swmr)),
# its Python extension swmr._core (built by `pip install .` through scikit-build-core), and the
# C++ tests (ctest). See the README section "The compiled core".
cmake_minimum_required(VERSION 3.18...4.5)
project(swmr VERSION 0.1.0 LANGUAGES CXX)

# scikit-build-core defines SKBUILD (to 2) when pip builds the wheel.
if(SKBUILD)
  set(SKBUILD ON)
  set(_swmr_python_default ON)
  set(_swmr_tests_default OFF)
else()
  set(SKBUILD OFF)
  set(_swmr_python_default OFF)
  set(_swmr_tests_default ${PROJECT_IS_TOP_LEVEL})
endif()
option(SWMR_NATIVE "Build the compiled core (OFF: pip installs the pure-Python package)" ON)
option(SWMR_PYTHON "Build the Python extension swmr._core" ${_swmr_python_default})
option(SWMR_TESTS "Build the C++ tests" ${_swmr_tests_default})
# The test-only bindings (swmr._core_testing: every leaf and stage function of the core, for
# tests/test_native.py); `pip install ".[test]" -C cmake.define.SWMR_TEST_BINDINGS=ON`.
option(SWMR_TEST_BINDINGS "Build the test-only extension swmr._core_testing" OFF)

if(SKBUILD AND NOT SWMR_NATIVE)
  # `pip install . -C cmake.define.SWMR_NATIVE=OFF`: nothing is compiled; the marker lets
  # swmr.native and the tests tell a deliberate pure-Python install from a broken build.
  file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/_core_disabled"
       "swmr was installed with SWMR_NATIVE=OFF: pure Python, no compiled core\n")
  install(FILES "${CMAKE_CURRENT_BINARY_DIR}/_core_disabled" DESTINATION swmr)
  message(STATUS "swmr: SWMR_NATIVE=OFF, installing the pure-Python package only")
  return()
endif()

# Bit-identity with the Python reference (CPython floats: every + - * / rounded once, libm for
# sin/cos/atan2/tanh/fmod). -ffp-contract=off: no fused multiply-add (a*b + c rounded once
# would differ from Python's two roundings; GCC contracts by default in GNU mode).
# -fno-fast-math: no reassociation, no reciprocal approximations, nan/inf/signed zeros kept.
# -O2 is pinned (not the build type's -O3) so the tested code is the installed code. These are
# PRIVATE: the installed headers hold no arithmetic of the step, so a find_package(swmr)
# consumer compiles with its own flags; the project's own targets that compile the core's
# inline code (the private headers: pymath, the stages) get them through swmr_internal.
set(SWMR_FP_FLAGS -ffp-contract=off -fno-fast-math)
set(SWMR_OPT_FLAGS -O2)

# math.hypot changed its squaring step in CPython 3.12; the core follows the Python it serves.
set(SWMR_CPYTHON_HYPOT 312 CACHE STRING "CPython hypot variant: 310 (3.10-3.11) or 312 (3.12+)")
# So did sum() of floats (compensated from 3.12).
set(SWMR_CPYTHON_SUM 312 CACHE STRING "CPython sum() of floats: 311 (left to right) or 312 (compensated)")

if(SWMR_PYTHON)
  find_package(Python 3.11 COMPONENTS Interpreter Development.Module REQUIRED)
  if(Python_VERSION VERSION_LESS 3.12)
    set(SWMR_CPYTHON_HYPOT 310 CACHE STRING "" FORCE)
    set(SWMR_CPYTHON_SUM 311 CACHE STRING "" FORCE)
  else()
    set(SWMR_CPYTHON_HYPOT 312 CACHE STRING "" FORCE)
    set(SWMR_CPYTHON_SUM 312 CACHE STRING "" FORCE)
  endif()
endif()

add_library(swmr_core STATIC
  cpp/src/geometry.cpp
  cpp/src/kinematics.cpp
  cpp/src/icr.cpp
  cpp/src/qp.cpp
  cpp/src/limits.cpp
  cpp/src/braking.cpp
  cpp/src/guards.cpp
  cpp/src/projective.cpp
  cpp/src/wedges.cpp
  cpp/src/controller.cpp
  cpp/src/validate.cpp
)
add_library(swmr::core ALIAS swmr_core)
set_target_properties(swmr_core PROPERTIES EXPORT_NAME core OUTPUT_NAME swmr_core
                      POSITION_INDEPENDENT_CODE ON)
target_compile_features(swmr_core PUBLIC cxx_std_17)
# The public headers (installed): the controller, its model and parameters (and their ranges),
# the status flags, validation and the value types. The stages and pymath are private
# (cpp/src/swmr), for the core, its bindings and its tests.
set(SWMR_PUBLIC_HEADERS
  cpp/include/swmr/controller.hpp
  cpp/include/swmr/model.hpp
  cpp/include/swmr/param_ranges.hpp
  cpp/include/swmr/status.hpp
  cpp/include/swmr/types.hpp
  cpp/include/swmr/validate.hpp
)
target_include_directories(swmr_core
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src)
set(SWMR_PRIVATE_DEFINITIONS SWMR_CPYTHON_HYPOT=${SWMR_CPYTHON_HYPOT}
                             SWMR_CPYTHON_SUM=${SWMR_CPYTHON_SUM})
target_compile_options(swmr_core PRIVATE ${SWMR_FP_FLAGS} ${SWMR_OPT_FLAGS} -Wall -Wextra)
target_compile_definitions(swmr_core PRIVATE ${SWMR_PRIVATE_DEFINITIONS})
target_link_libraries(swmr_core PUBLIC m)

# The project's own targets that include the private headers (bindings, C++ tests): the core,
# the private include directory, the floating-point flags and pymath's CPython variants. Not
# installed, not exported.
add_library(swmr_internal INTERFACE)
target_link_libraries(swmr_internal INTERFACE swmr_core)
target_include_directories(swmr_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src)
target_compile_options(swmr_internal INTERFACE ${SWMR_FP_FLAGS})
target_compile_definitions(swmr_internal INTERFACE ${SWMR_PRIVATE_DEFINITIONS})

if(SWMR_PYTHON)
  execute_process(
    COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
    OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
  find_package(nanobind CONFIG REQUIRED)
  # swmr._core, shipped: the controller behind swmr.Controller (and swmr.frc).
  nanobind_add_module(_core NB_STATIC NOMINSIZE cpp/python/controller_bindings.cpp)
  target_link_libraries(_core PRIVATE swmr_internal)
  target_compile_options(_core PRIVATE ${SWMR_OPT_FLAGS})
  install(TARGETS _core LIBRARY DESTINATION swmr)
  if(SWMR_TEST_BINDINGS)
    # swmr._core_testing, for the tests only: the leaf and stage functions, validate().
    nanobind_add_module(_core_testing NB_STATIC NOMINSIZE cpp/python/core_bindings.cpp
                        cpp/python/stage_bindings.cpp)
    target_link_libraries(_core_testing PRIVATE swmr_internal)
    target_compile_options(_core_testing PRIVATE ${SWMR_OPT_FLAGS})
    install(TARGETS _core_testing LIBRARY DESTINATION swmr)
  endif()
endif()

if(NOT SKBUILD)
  include(GNUInstallDirs)
  include(CMakePackageConfigHelpers)
  install(TARGETS swmr_core EXPORT swmrTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(FILES ${SWMR_PUBLIC_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/swmr)
  install(EXPORT swmrTargets NAMESPACE swmr::
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/swmr)
  configure_package_config_file(cpp/cmake/swmrConfig.cmake.in
    "${CMAKE_CURRENT_BINARY_DIR}/swmrConfig.cmake"
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/swmr)
  write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/swmrConfigVersion.cmake"
    COMPATIBILITY SameMinorVersion)
  install(FILES "${CMAKE_CURRENT_BINARY_DIR}/swmrConfig.cmake"
                "${CMAKE_CURRENT_BINARY_DIR}/swmrConfigVersion.cmake"
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/swmr)
endif()

if(SWMR_TESTS)
  enable_testing()
  add_subdirectory(cpp/tests)
  # The example uses the public API only: built as a consumer's code is (no private flags).
  add_executable(swmr_benchmark cpp/examples/benchmark.cpp)
  target_link_libraries(swmr_benchmark PRIVATE swmr_core)
  target_compile_options(swmr_benchmark PRIVATE ${SWMR_OPT_FLAGS})
  add_test(NAME example_benchmark COMMAND swmr_benchmark)
  add_test(NAME example_benchmark_2ms COMMAND swmr_benchmark 0.002)
  # Bad arguments: a one-line message naming them and exit code 2, never a crash.
  foreach(bad abc 0 -1 1 nan 0.01x)
    add_test(NAME example_benchmark_rejects_${bad}
             COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:swmr_benchmark> -DARG=${bad} -DEXPECTED=2
                     "-DMATCH=DT.*${bad}" -P ${CMAKE_CURRENT_SOURCE_DIR}/cpp/examples/expect_exit.cmake)
  endforeach()
endif()
