# The intersection unit tests: every *.cpp here is a public test file (Catch2, tags [sphere],
# [triangle], [stability]), built against one tree. The grader builds the same files against each
# submission (see IntersectionTests.cmake); here they are built against RT_TEST_TREE.
include(${CMAKE_CURRENT_SOURCE_DIR}/IntersectionTests.cmake)

# In the instructor's repository the tests check the solution (they must pass); in a student's
# handout, where solution/ is absent, they check the student's own starter tree.
if(RT_HAVE_SOLUTION)
  set(RT_TEST_TREE solution CACHE STRING "The tree the intersection tests are built against")
else()
  set(RT_TEST_TREE starter CACHE STRING "The tree the intersection tests are built against")
endif()

rt_add_intersection_tests(rt-intersection-tests rt_tree_${RT_TEST_TREE} ${RT_PUBLIC_TEST_SOURCES})
catch_discover_tests(rt-intersection-tests TEST_PREFIX "${RT_TEST_TREE}: " PROPERTIES LABELS "intersect")
if(RT_HAVE_SOLUTION)
  # The double solution must pass the same tests: student code is meant to compile either way.
  rt_add_intersection_tests(rt-intersection-tests-double rt_tree_solution_double ${RT_PUBLIC_TEST_SOURCES})
  catch_discover_tests(rt-intersection-tests-double TEST_PREFIX "solution_double: " PROPERTIES LABELS "intersect")
endif()
