cmake_minimum_required(VERSION 3.22)
project(polyshear VERSION 0.1.0 LANGUAGES C CXX)

# ---------------------------------------------------------------------------------------------
# Build type and flags. Release (-O3) unless told otherwise; warnings as errors in CI.
# ---------------------------------------------------------------------------------------------
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O3 -g -DNDEBUG")
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(DEFINED ENV{CI} AND "$ENV{CI}" STREQUAL "true")
  set(_werror_default ON)
else()
  set(_werror_default OFF)
endif()
option(POLYSHEAR_WERROR "Treat compiler warnings as errors" ${_werror_default})
option(POLYSHEAR_OPENMP "Use OpenMP when it is found" ON)
option(POLYSHEAR_NATIVE "Compile for the build machine's CPU (-march=native; the same bits as the generic build)" ON)

set(POLYSHEAR_WARNINGS -Wall -Wextra -Wpedantic)
if(POLYSHEAR_WERROR)
  list(APPEND POLYSHEAR_WARNINGS -Werror)
endif()

# All executables land in build/bin so the workflow and the tests find them in one place.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# ---------------------------------------------------------------------------------------------
# Dependencies (all Debian packages; scripts/install-deps.sh installs them)
# ---------------------------------------------------------------------------------------------
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(GSL REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(CLI11 REQUIRED)
find_package(doctest REQUIRED)
if(POLYSHEAR_OPENMP)
  find_package(OpenMP COMPONENTS CXX)
endif()

# Version string: the project version plus the git commit, taken at every build (cmake/version.cmake;
# a configure-time value went stale when commits were built without re-running cmake).
find_package(Git QUIET)
set(POLYSHEAR_VERSION_ARGS -DSRC=${CMAKE_SOURCE_DIR}/src/polyshear/core/version.cpp.in
    -DDST=${CMAKE_BINARY_DIR}/generated/version.cpp -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
    -DGIT_EXECUTABLE=${GIT_EXECUTABLE} -DPROJECT_VERSION=${PROJECT_VERSION})
execute_process(COMMAND ${CMAKE_COMMAND} ${POLYSHEAR_VERSION_ARGS} -P ${CMAKE_SOURCE_DIR}/cmake/version.cmake)
add_custom_target(polyshear_version
  COMMAND ${CMAKE_COMMAND} ${POLYSHEAR_VERSION_ARGS} -P ${CMAKE_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/version.cpp
  COMMENT "polyshear version string from git describe")

# ---------------------------------------------------------------------------------------------
# Core library: every .cpp under src/polyshear (one concept per file pair).
# ---------------------------------------------------------------------------------------------
file(GLOB_RECURSE POLYSHEAR_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/polyshear/*.cpp)
add_library(polyshear_core STATIC ${POLYSHEAR_SOURCES} ${CMAKE_BINARY_DIR}/generated/version.cpp)
target_include_directories(polyshear_core PUBLIC ${CMAKE_SOURCE_DIR}/src)
add_dependencies(polyshear_core polyshear_version)
target_compile_options(polyshear_core PRIVATE ${POLYSHEAR_WARNINGS})
target_link_libraries(polyshear_core PUBLIC Eigen3::Eigen GSL::gsl ${HDF5_C_LIBRARIES})
target_include_directories(polyshear_core SYSTEM PUBLIC ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(polyshear_core PUBLIC ${HDF5_C_DEFINITIONS})
if(OpenMP_CXX_FOUND)
  target_link_libraries(polyshear_core PUBLIC OpenMP::OpenMP_CXX)
  target_compile_definitions(polyshear_core PUBLIC POLYSHEAR_HAVE_OPENMP=1)
endif()
# Floating point (docs/performance.md, ninth session): no contraction of a * b + c into fused
# multiply-adds, so that every instruction set gives the same bits (-march=native changes the speed,
# not the results); sqrt without errno, so that loops with square roots vectorise; OpenMP's simd
# pragmas also without OpenMP.
target_compile_options(polyshear_core PUBLIC -ffp-contract=off -fno-math-errno -fopenmp-simd)
if(POLYSHEAR_NATIVE)
  target_compile_options(polyshear_core PUBLIC -march=native)
endif()

# ---------------------------------------------------------------------------------------------
# Tools: one executable per tools/<name>.cpp (thin mains).
# ---------------------------------------------------------------------------------------------
file(GLOB POLYSHEAR_TOOLS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tools/*.cpp)
set(POLYSHEAR_TOOL_TARGETS)
foreach(src ${POLYSHEAR_TOOLS})
  get_filename_component(tool ${src} NAME_WE)
  add_executable(${tool} ${src})
  target_compile_options(${tool} PRIVATE ${POLYSHEAR_WARNINGS})
  target_link_libraries(${tool} PRIVATE polyshear_core CLI11::CLI11)
  list(APPEND POLYSHEAR_TOOL_TARGETS ${tool})
endforeach()
install(TARGETS ${POLYSHEAR_TOOL_TARGETS} RUNTIME DESTINATION bin)

# ---------------------------------------------------------------------------------------------
# Tests: one doctest executable; ctest runs it once per label (unit, cli, slow), selected by
# doctest test-suite name prefix ("unit/...", "cli/...", "slow/...").
# ---------------------------------------------------------------------------------------------
enable_testing()
file(GLOB POLYSHEAR_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/*.cpp)
add_executable(polyshear_tests ${POLYSHEAR_TEST_SOURCES})
target_compile_options(polyshear_tests PRIVATE ${POLYSHEAR_WARNINGS})
target_link_libraries(polyshear_tests PRIVATE polyshear_core doctest::doctest)
target_compile_definitions(polyshear_tests PRIVATE
  POLYSHEAR_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
  POLYSHEAR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
if(POLYSHEAR_TOOL_TARGETS)
  add_dependencies(polyshear_tests ${POLYSHEAR_TOOL_TARGETS})
endif()
foreach(label unit cli slow)
  add_test(NAME ${label} COMMAND polyshear_tests --test-suite=${label}/* --no-intro=true)
  set_tests_properties(${label} PROPERTIES LABELS ${label})
endforeach()
set_tests_properties(slow PROPERTIES TIMEOUT 900)

# bench/neighbor-bench: the Verlet-list build alone on a checkpoint's packing (docs/performance.md;
# `cmake --build build --target neighbor-bench`).
add_executable(neighbor-bench EXCLUDE_FROM_ALL bench/neighbor-bench.cpp)
target_link_libraries(neighbor-bench PRIVATE polyshear_core)
# validation/list-check: the Verlet list against brute force through a whole run of a scene
# (validation/run-list-check.sh; `cmake --build build --target list-check`).
add_executable(list-check EXCLUDE_FROM_ALL validation/list-check.cpp)
target_link_libraries(list-check PRIVATE polyshear_core)
# bench/core-latency: how far apart the two CPUs are for shared data (bench/threads.sh prints it;
# `cmake --build build --target core-latency`).
add_executable(core-latency EXCLUDE_FROM_ALL bench/core-latency.cpp)
find_package(Threads REQUIRED)
target_link_libraries(core-latency PRIVATE Threads::Threads)
