# Catch2 for the kit's test binaries, either generation: Catch2 3 where the system has it (Debian
# 13, Ubuntu 24.04), else Catch2 2.13 (Debian 12, Ubuntu 22.04, Gradescope's image). Included by
# every folder that makes a test binary (the targets of a find_package are seen in its own folder
# and below). The test files include "catch_compat.hpp" (tests/public), which takes the matching
# header; catch_discover_tests comes from the Catch.cmake of the Catch2 found.
find_package(Catch2 3 CONFIG QUIET)
if(NOT Catch2_FOUND)
  find_package(Catch2 2.13 CONFIG REQUIRED)
endif()
include(Catch)
string(REGEX MATCH "^[0-9]+" RT_CATCH2_MAJOR "${Catch2_VERSION}")
set(RT_CATCH2_COMPAT_DIR ${CMAKE_CURRENT_LIST_DIR}/../tests/public)
get_property(reported GLOBAL PROPERTY RT_CATCH2_REPORTED)
if(NOT reported)
  message(STATUS "The tests' Catch2: ${Catch2_VERSION}")
  set_property(GLOBAL PROPERTY RT_CATCH2_REPORTED ON)
endif()

# rt_link_catch2(TARGET): TARGET is a test binary with Catch2's own main().
function(rt_link_catch2 target)
  target_link_libraries(${target} PRIVATE Catch2::Catch2WithMain)
  target_include_directories(${target} PRIVATE ${RT_CATCH2_COMPAT_DIR})
  target_compile_definitions(${target} PRIVATE RT_CATCH2_MAJOR=${RT_CATCH2_MAJOR})
endfunction()
