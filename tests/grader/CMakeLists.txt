# The grader's own tests (label "grader"): the mistakes catalogue, the calibration trees, the
# hostile fixtures graded by rt-grade, and the Gradescope/handout packages.
find_package(Catch2 2 REQUIRED)
include(Catch)
find_package(Python3 REQUIRED COMPONENTS Interpreter)
include(${CMAKE_SOURCE_DIR}/grader/mistakes/mistakes.cmake)

add_executable(rt-test-mistakes test_mistakes.cpp main.cpp)
target_link_libraries(rt-test-mistakes PRIVATE rt::mistakes Catch2::Catch2)
catch_discover_tests(rt-test-mistakes TEST_PREFIX "grader.mistakes: " PROPERTIES LABELS grader)

# Every catalogued mistake applies to today's solution and compiles, in float and in double.
add_test(NAME "grader.mistakes: every mistake materialises and compiles"
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_trees.py
                 --root ${CMAKE_SOURCE_DIR} --mistakes-bin $<TARGET_FILE:rt-mistakes>
                 --cxx ${CMAKE_CXX_COMPILER} --work ${CMAKE_CURRENT_BINARY_DIR}/trees)
set_tests_properties("grader.mistakes: every mistake materialises and compiles" PROPERTIES LABELS grader TIMEOUT 120)

# Trees graded by rt-grade exactly as a user runs it (grade_trees.py says what each must get).
# rt-grade is defined later (grader/ comes after tests/ in the top-level CMakeLists): refer to it by path.
if(EXISTS ${CMAKE_SOURCE_DIR}/grader/CMakeLists.txt AND RT_HAVE_SOLUTION)
  foreach(set fixtures mistakes calibration)
    add_test(NAME "grader.${set}: rt-grade gives each tree the points it deserves"
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/grade_trees.py ${set}
                     --root ${CMAKE_SOURCE_DIR} --rt-grade ${CMAKE_BINARY_DIR}/rt-grade
                     --mistakes-bin $<TARGET_FILE:rt-mistakes> --work ${CMAKE_CURRENT_BINARY_DIR}/graded/${set} --jobs 2)
    # Each grades many trees two at a time: run them one after the other, not against each other.
    set_tests_properties("grader.${set}: rt-grade gives each tree the points it deserves" PROPERTIES
                         LABELS grader TIMEOUT 900 RUN_SERIAL ON)
  endforeach()
endif()
