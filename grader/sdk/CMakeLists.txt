# Builds a tree's grading worker against the framework SDK (the folder this file sits in):
#   cmake -S SDK/tree -B OUT -G Ninja -DRT_TREE_DIR=PATH [-DRT_TREE_PRECISIONS="float;double"]
# makes OUT/rt-grade-worker-float (and -double).
# Only the tree's intersect.cpp and trace.cpp and a one-line entry compile. The SDK holds the
# framework's headers and libraries and nothing else of the kit: it is all a submission's
# compiler sees.
cmake_minimum_required(VERSION 3.22)
project(rt_tree_worker LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT RT_TREE_DIR)
  message(FATAL_ERROR "RT_TREE_DIR must name the tree to build (a folder with intersect.cpp and trace.cpp)")
endif()
include(${CMAKE_CURRENT_LIST_DIR}/../rt-sdk-config.cmake)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

if(NOT RT_TREE_PRECISIONS)
  set(RT_TREE_PRECISIONS float)
endif()
# RT_TREE_TRACE_OBJECT (a build of one precision): the object of a trace.cpp that is this tree's,
# byte for byte, compiled by an earlier build of this file with the same compiler and flags. The
# grader passes the solution's when a submission's trace.cpp is the kit's own, and it is linked
# instead of compiling the file again.
set(trace_source ${RT_TREE_DIR}/trace.cpp)
if(RT_TREE_TRACE_OBJECT)
  list(LENGTH RT_TREE_PRECISIONS precision_count)
  if(NOT precision_count EQUAL 1)
    message(FATAL_ERROR "RT_TREE_TRACE_OBJECT serves a build of one precision, not ${RT_TREE_PRECISIONS}")
  endif()
  set(trace_source ${RT_TREE_TRACE_OBJECT})
endif()
foreach(precision ${RT_TREE_PRECISIONS})
  add_executable(rt-grade-worker-${precision}
    ${RT_TREE_DIR}/intersect.cpp ${trace_source} ${CMAKE_CURRENT_LIST_DIR}/worker_entry.cpp)
  target_link_libraries(rt-grade-worker-${precision} PRIVATE rt::grade_worker_${precision})
  # Student code: warnings on, but an unused parameter in a stub is expected.
  target_compile_options(rt-grade-worker-${precision} PRIVATE -Wall -Wextra -Wno-unused-parameter)
endforeach()
# The precompiled contract (cmake/RtSdk.cmake), where GCC made one: for the tree's two files.
set(pch_options)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND EXISTS ${CMAKE_CURRENT_LIST_DIR}/../pch/student.hpp.gch)
  set(pch_options "-include;${CMAKE_CURRENT_LIST_DIR}/../pch/student.hpp")
endif()
# trace.cpp gets rt/trace.hpp whichever header it includes: a trace.cpp of an earlier handout
# includes rt/student.hpp alone, which held the scene then, and must still compile.
set_source_files_properties(${RT_TREE_DIR}/intersect.cpp PROPERTIES COMPILE_OPTIONS "${pch_options}")
set_source_files_properties(${RT_TREE_DIR}/trace.cpp PROPERTIES COMPILE_OPTIONS "${pch_options};-include;rt/trace.hpp")
