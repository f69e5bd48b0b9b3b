# The instructor's side of the kit, never part of a student's handout: the headers the lab and the
# grader share, the programs that work on the kit itself, and benches (programs that measure and
# print numbers, assert nothing and are not run by ctest; the lab's rt-bench and grader/bench/ are
# the others).

# rt/oracle.hpp: the long-double reference answers the lab and the grader's differential test
# judge intersection code by. (Not in framework/: a handout must not carry a correct routine.)
add_library(rt_oracle INTERFACE)
add_library(rt::oracle ALIAS rt_oracle)
target_include_directories(rt_oracle INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rt_oracle INTERFACE glm::glm)

if(RT_HAVE_SOLUTION)
  # Generates starter/ from solution/ (./rt starter), checks that they agree, and lists the
  # solution's own lines for the handout's guard (grader/package/package.py).
  add_executable(rt-make-starter make_starter.cpp)
  target_include_directories(rt-make-starter PRIVATE ${RT_FRAMEWORK_SOURCE_DIR}/include)  # rt/files.hpp
  rt_warnings(rt-make-starter)
  set_target_properties(rt-make-starter PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endif()

# Load times and peak memory of the scene loader on large and hostile files it writes itself.
add_executable(rt-load-bench load_bench.cpp)
target_link_libraries(rt-load-bench PRIVATE rt::framework_float CLI11::CLI11)
rt_warnings(rt-load-bench)
set_target_properties(rt-load-bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

if(RT_HAVE_SOLUTION)
  # How fast the solution renders the fixed scenes (./rt speed).
  add_executable(rt-scene-bench scene_bench.cpp)
  target_link_libraries(rt-scene-bench PRIVATE rt_tree_solution CLI11::CLI11)
  set_target_properties(rt-scene-bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endif()

if(RT_HAVE_SOLUTION AND EXISTS ${CMAKE_SOURCE_DIR}/grader/grading.cmake AND EXISTS ${CMAKE_SOURCE_DIR}/grader/mistakes/mistakes.cmake)
  # What each catalogued mistake does to the public scenes, scored as the grader scores it: the
  # mistakes' "scenes" and the instructor guide's table (./rt catalogue; catalogue.cpp says how).
  include(${CMAKE_SOURCE_DIR}/grader/grading.cmake)
  include(${CMAKE_SOURCE_DIR}/grader/mistakes/mistakes.cmake)
  add_executable(rt-catalogue catalogue.cpp)
  target_link_libraries(rt-catalogue PRIVATE rt::grading rt::mistakes rt::framework_float rt::imageio nlohmann_json::nlohmann_json)
  rt_warnings(rt-catalogue)
  set_target_properties(rt-catalogue PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  # It renders with these: a build of rt-catalogue is one it can run.
  add_dependencies(rt-catalogue rt-render-solution rt-render-solution_double)
endif()
