# The lab's tests (ctest label "lab"): what the variants teach, and the bench's quick run.
include(RtCatch2)

add_executable(rt-lab-tests test_lab.cpp)
target_link_libraries(rt-lab-tests PRIVATE rt::lab)
rt_link_catch2(rt-lab-tests)
rt_warnings(rt-lab-tests)
catch_discover_tests(rt-lab-tests TEST_PREFIX "lab: " PROPERTIES LABELS "lab")

# ./rt bench --quick, as CI runs it: it must finish, and its summary must name every variant.
add_test(NAME "lab: rt-bench --quick writes every variant"
         COMMAND ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:rt-bench> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/bench-quick
                 -DSCENES=${CMAKE_SOURCE_DIR}/scenes
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_bench.cmake)
set_tests_properties("lab: rt-bench --quick writes every variant" PROPERTIES LABELS "lab" TIMEOUT 180
                     FIXTURES_SETUP lab_bench_quick)

# The grader's "stability at the extremes" group (tests/public/test_stability.cpp) runs with the
# public tests, against the solution in float and in double (ctest label "intersect").
