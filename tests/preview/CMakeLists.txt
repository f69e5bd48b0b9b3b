# The preview's tests: its screenshots (window and OSMesa) against ./rt render's PNG, the heat
# map, --tree PATH, the messages for a missing display, a bad scene and a bad command line, the
# render server, the frame policy, the views' table, and the real window driven with xdotool
# under Xvfb (a hanging tree, a crashing tree, a compile error after R, a click). They compare
# with the solution's render, so a handout (no solution) has none of them.
if(NOT RT_HAVE_SOLUTION OR NOT TARGET rt-preview)
  return()
endif()

add_executable(rt-preview-tests test_preview.cpp test_orbit.cpp test_frame_policy.cpp test_render_process.cpp
                                test_window.cpp test_views.cpp)
target_link_libraries(rt-preview-tests PRIVATE rt_preview_core rt::imageio glm::glm nlohmann_json::nlohmann_json)
rt_link_catch2(rt-preview-tests)
target_compile_definitions(rt-preview-tests PRIVATE
  RT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  RT_PREVIEW="$<TARGET_FILE:rt-preview>"
  RT_PREVIEW_SERVER="$<TARGET_FILE:rt-preview-server>"
  RT_SOLUTION_MODULE="${CMAKE_BINARY_DIR}/rt-tree-solution.so"
  RT_RENDER_SOLUTION="$<TARGET_FILE:rt-render-solution>"
  RT_RENDER_STARTER="$<TARGET_FILE:rt-render-starter>"
  RT_TEST_OUT="${CMAKE_CURRENT_BINARY_DIR}/out")
rt_warnings(rt-preview-tests)
add_dependencies(rt-preview-tests rt-preview rt-render-solution rt-render-starter)
# The window tests ([window]) drive the one X display of the suite (xvfb-run) with xdotool, which
# finds a window by its title: one at a time (RESOURCE_LOCK), each beside at most one other test of
# one core. The rest share the cores as ctest -j schedules them. Their deadlines are generous (a
# hang reported within its 2 s limit plus 3 s), and the grader's tests, which take both cores
# (PROCESSORS 2), never run beside them.
catch_discover_tests(rt-preview-tests TEST_SPEC "[window]" PROPERTIES LABELS "preview" TIMEOUT 300 RESOURCE_LOCK x_display)
catch_discover_tests(rt-preview-tests TEST_SPEC "~[window]" PROPERTIES LABELS "preview" TIMEOUT 300)
