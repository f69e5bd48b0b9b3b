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
