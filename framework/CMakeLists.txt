set(RT_FRAMEWORK_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR} CACHE INTERNAL "")

# The framework in both precisions: rt::framework_float and rt::framework_double.
function(rt_add_framework PRECISION)
  set(lib rt_framework_${PRECISION})
  add_library(${lib} STATIC
    src/camera.cpp src/hit.cpp src/bvh.cpp src/schedule.cpp src/scene.cpp src/json_lines.cpp src/progress.cpp)
  add_library(rt::framework_${PRECISION} ALIAS ${lib})
  set_target_properties(${lib} PROPERTIES EXPORT_NAME framework_${PRECISION})
  target_include_directories(${lib} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
  target_link_libraries(${lib} PUBLIC glm::glm Threads::Threads
                               PRIVATE tinyobjloader::tinyobjloader)
  rt_warnings(${lib})
  if(PRECISION STREQUAL "double")
    target_compile_definitions(${lib} PUBLIC RT_REAL_DOUBLE)
  endif()
  # GLM's experimental extensions (gtx) are used for nothing; keep its defaults otherwise.
  set_property(TARGET ${lib} PROPERTY POSITION_INDEPENDENT_CODE ON)

  # The render command, less the tree: main() and its options.
  set(app rt_render_app_${PRECISION})
  add_library(${app} STATIC apps/render.cpp apps/render_watch.cpp)
  add_library(rt::render_app_${PRECISION} ALIAS ${app})
  set_target_properties(${app} PROPERTIES EXPORT_NAME render_app_${PRECISION})
  target_link_libraries(${app} PUBLIC ${lib} rt_imageio CLI11::CLI11)
  rt_warnings(${app})

  set_property(GLOBAL APPEND PROPERTY RT_EXPORTED_TARGETS ${lib} ${app})
endfunction()

# Image files: the only place OpenImageIO is included.
add_library(rt_imageio STATIC src/image_io.cpp)
add_library(rt::imageio ALIAS rt_imageio)
set_target_properties(rt_imageio PROPERTIES EXPORT_NAME imageio)
target_include_directories(rt_imageio PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(rt_imageio PUBLIC glm::glm PRIVATE PkgConfig::OpenImageIO)
rt_warnings(rt_imageio)
set_property(GLOBAL APPEND PROPERTY RT_EXPORTED_TARGETS rt_imageio)

# The grader's image comparison (rt/compare.hpp): rt-grade scores with it, and the preview counts
# with it, in the kit and in a student's handout (which has no grader/).
add_library(rt_compare STATIC src/compare.cpp)
add_library(rt::compare ALIAS rt_compare)
target_include_directories(rt_compare PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(rt_compare PUBLIC glm::glm)
rt_warnings(rt_compare)

# A student's handout (no solution/) builds only what a student uses: the float framework (double
# with RT_DOUBLE).
set(RT_INSTRUCTOR_KIT OFF)
if(EXISTS ${CMAKE_SOURCE_DIR}/solution/intersect.cpp)
  set(RT_INSTRUCTOR_KIT ON)
endif()
rt_add_framework(float)
if(RT_INSTRUCTOR_KIT OR RT_DOUBLE)
  rt_add_framework(double)
endif()

if(RT_BUILD_PREVIEW AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/apps/preview/CMakeLists.txt)
  add_subdirectory(apps/preview)
endif()
