# The instructor's tools: programs that work on the kit itself (never part of a student's handout).

# Generates starter/ from solution/ (./rt starter), checks that they agree, and lists the solution's
# own lines for the handout's guard (grader/package/package.py).
add_executable(rt-make-starter make_starter.cpp)
rt_warnings(rt-make-starter)
set_target_properties(rt-make-starter PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
