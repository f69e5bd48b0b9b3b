cmake_minimum_required(VERSION 3.22)
project(raytracing_kit VERSION 0.1 LANGUAGES C CXX)

# The kit: the framework students never edit, the starter and solution trees, the grader's
# intersection tests, the preview, the lab. docs/architecture.md maps the folders.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RT_DOUBLE "Build the default trees with rt::real = double" OFF)
option(RT_BUILD_TESTS "Build the tests" ON)
option(RT_BUILD_PREVIEW "Build the GLFW/OSMesa preview" ON)
option(RT_BUILD_LAB "Build the speed-versus-accuracy lab" ON)
option(RT_BUILD_GRADER "Build the grader" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(RtDependencies)
include(RtTree)

enable_testing()

add_subdirectory(framework)

# The trees present in this checkout. A handout has no solution/.
rt_add_tree(starter ${CMAKE_CURRENT_SOURCE_DIR}/starter)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/solution/intersect.cpp)
  rt_add_tree(solution ${CMAKE_CURRENT_SOURCE_DIR}/solution)
  rt_add_tree(solution_double ${CMAKE_CURRENT_SOURCE_DIR}/solution PRECISION double)
  set(RT_HAVE_SOLUTION ON)
endif()
# The instructor's headers (the oracle), tools and benches; a handout has no tools/.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tools/CMakeLists.txt)
  add_subdirectory(tools)
endif()

if(RT_BUILD_TESTS)
  # The public intersection tests (tests/public, the students' tests), against this checkout's test
  # tree (the grader compiles the same files into rt-grade for submissions; here they run as plain
  # Catch2 cases under ctest). The project's own tests (tests/CMakeLists.txt) are not in a handout.
  add_subdirectory(tests/public)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/CMakeLists.txt)
    add_subdirectory(tests)
  endif()
endif()

if(RT_BUILD_GRADER AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/grader/CMakeLists.txt)
  add_subdirectory(grader)
  include(RtSdk)
  rt_export_sdk()
  add_dependencies(rt-grade rt-sdk)
endif()
if(RT_BUILD_LAB AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/lab/CMakeLists.txt)
  add_subdirectory(lab)
endif()

# Lets a separate build of one tree (./rt render --tree PATH, the grader) reuse this framework.
rt_export_framework()
