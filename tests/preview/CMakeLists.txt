# The preview's tests: its screenshots (window and OSMesa) against ./rt render's PNG, the heat
# map, --tree PATH, and the messages for a missing display and a bad scene. They compare with the
# solution's render, so a handout (no solution) has none of them.
if(NOT RT_HAVE_SOLUTION OR NOT TARGET rt-preview)
  return()
endif()

add_executable(rt-preview-tests test_preview.cpp test_orbit.cpp ${CMAKE_SOURCE_DIR}/framework/apps/preview/orbit.cpp)
target_include_directories(rt-preview-tests PRIVATE ${CMAKE_SOURCE_DIR}/framework/apps/preview)
target_link_libraries(rt-preview-tests PRIVATE rt::imageio glm::glm Catch2::Catch2WithMain)
target_compile_definitions(rt-preview-tests PRIVATE
  RT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  RT_PREVIEW="$<TARGET_FILE:rt-preview>"
  RT_RENDER_SOLUTION="$<TARGET_FILE:rt-render-solution>"
  RT_RENDER_STARTER="$<TARGET_FILE:rt-render-starter>"
  RT_TEST_OUT="${CMAKE_CURRENT_BINARY_DIR}/out")
rt_warnings(rt-preview-tests)
add_dependencies(rt-preview-tests rt-preview rt-render-solution rt-render-starter)
catch_discover_tests(rt-preview-tests PROPERTIES LABELS "preview" TIMEOUT 180)
