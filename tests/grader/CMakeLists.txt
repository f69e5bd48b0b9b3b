# The grader's own tests (label "grader"): the mistakes catalogue, the calibration trees, the
# hostile fixtures graded by rt-grade, and the Gradescope/handout packages.
find_package(Catch2 2 REQUIRED)
include(Catch)
find_package(Python3 REQUIRED COMPONENTS Interpreter)
include(${CMAKE_SOURCE_DIR}/grader/mistakes/mistakes.cmake)

add_executable(rt-test-mistakes test_mistakes.cpp)
target_link_libraries(rt-test-mistakes PRIVATE rt::mistakes Catch2::Catch2WithMain)
catch_discover_tests(rt-test-mistakes TEST_PREFIX "grader.mistakes: " PROPERTIES LABELS grader)

# Every catalogued mistake applies to today's solution and compiles, in float and in double.
if(RT_HAVE_SOLUTION)
add_test(NAME "grader.mistakes: every mistake materialises and compiles"
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_trees.py
                 --root ${CMAKE_SOURCE_DIR} --mistakes-bin $<TARGET_FILE:rt-mistakes>
                 --cxx ${CMAKE_CXX_COMPILER} --work ${CMAKE_CURRENT_BINARY_DIR}/trees)
set_tests_properties("grader.mistakes: every mistake materialises and compiles" PROPERTIES LABELS grader TIMEOUT 300)
endif()

# Trees graded by rt-grade exactly as a user runs it (grade_trees.py says what each must get).
# rt-grade is defined later (grader/ comes after tests/ in the top-level CMakeLists): refer to it by path.
# Every fixture, mistake and calibration tree is graded: about 4.5 minutes of the suite on an idle
# 2-core machine (measured with ctest -j2 -L grader). -DRT_GRADER_FULL_TESTS=OFF grades a few trees
# of each set, for a quicker loop while working on the grader.
option(RT_GRADER_FULL_TESTS "Grade every fixture, mistake and calibration tree in the test suite" ON)
if(EXISTS ${CMAKE_SOURCE_DIR}/grader/CMakeLists.txt AND RT_HAVE_SOLUTION)
  set(quick_fixtures crash_in_triangle does_not_compile fake_output writes_outside two_bugs does_nothing)
  set(quick_mistakes farther_root d_wrong_sign)
  set(quick_calibration stable_moller_trumbore slides_literal)
  foreach(set fixtures mistakes calibration)
    set(only)
    set(what "a few trees")
    if(NOT RT_GRADER_FULL_TESTS)
      foreach(name ${quick_${set}})
        list(APPEND only --only ${name})
      endforeach()
    else()
      set(what "every tree")
    endif()
    set(name "grader.${set}: rt-grade gives ${what} the points they deserve")
    add_test(NAME "${name}"
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/grade_trees.py ${set} ${only}
                     --root ${CMAKE_SOURCE_DIR} --rt-grade ${CMAKE_BINARY_DIR}/rt-grade
                     --mistakes-bin $<TARGET_FILE:rt-mistakes> --work ${CMAKE_CURRENT_BINARY_DIR}/graded/${set} --jobs 2)
    # Each grades its trees two at a time: it takes both cores of a ctest -j2.
    set_tests_properties("${name}" PROPERTIES LABELS grader TIMEOUT 1200 PROCESSORS 2)
    # The same trees, each graded for ten seeds on what a seed changes alone (variations and
    # random rays): their points may spread by half a point at most.
    set(name "grader.seeds: ${what} of the ${set} score within 0.5 point over 10 seeds")
    add_test(NAME "${name}"
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/grade_trees.py ${set} ${only} --seeds 10
                     --root ${CMAKE_SOURCE_DIR} --rt-grade ${CMAKE_BINARY_DIR}/rt-grade
                     --mistakes-bin $<TARGET_FILE:rt-mistakes> --work ${CMAKE_CURRENT_BINARY_DIR}/seeds/${set} --jobs 2)
    set_tests_properties("${name}" PROPERTIES LABELS grader TIMEOUT 1800 PROCESSORS 2)
  endforeach()
endif()

# The zips: the handout builds on its own and holds no solution code; the autograder zip is
# complete and its run_autograder grades a submission in a stand-in /autograder.
if(RT_HAVE_SOLUTION)
  add_test(NAME "grader.package: the handout unzips, builds on its own and holds no solution code"
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_packages.py handout
                   --root ${CMAKE_SOURCE_DIR} --work ${CMAKE_CURRENT_BINARY_DIR}/packages)
  set_tests_properties("grader.package: the handout unzips, builds on its own and holds no solution code"
                       PROPERTIES LABELS grader TIMEOUT 900 PROCESSORS 2)
  if(EXISTS ${CMAKE_SOURCE_DIR}/grader/CMakeLists.txt)
    add_test(NAME "grader.package: the autograder zip is complete and run_autograder grades"
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_packages.py gradescope
                     --root ${CMAKE_SOURCE_DIR} --work ${CMAKE_CURRENT_BINARY_DIR}/packages
                     --rt-grade ${CMAKE_BINARY_DIR}/rt-grade)
    set_tests_properties("grader.package: the autograder zip is complete and run_autograder grades"
                         PROPERTIES LABELS grader TIMEOUT 600 PROCESSORS 2)
  endif()
endif()
