# rt-preview: the live GLFW window, its OSMesa headless path and its benchmark.
find_package(glfw3 3.3 CONFIG REQUIRED)
pkg_check_modules(OSMesa REQUIRED IMPORTED_TARGET osmesa)
find_program(RT_GLAD glad REQUIRED)

# One GL loader for both contexts (GLFW's and OSMesa's), generated here and never committed.
set(glad_dir ${CMAKE_CURRENT_BINARY_DIR}/glad)
add_custom_command(
  OUTPUT ${glad_dir}/src/gl.c ${glad_dir}/include/glad/gl.h
  COMMAND ${RT_GLAD} --quiet --reproducible --api gl:core=3.3 --extensions= --out-path ${glad_dir} c
  VERBATIM
  COMMENT "Generating the GL 3.3 core loader (glad)")
add_library(rt_glad STATIC ${glad_dir}/src/gl.c)
target_include_directories(rt_glad PUBLIC ${glad_dir}/include)

pkg_check_modules(imgui REQUIRED IMPORTED_TARGET imgui)

# The parts of the window that need no GL: the render servers' management, the frame policy,
# the trees' builds, the views and the session. The unit tests link them too.
add_library(rt_preview_core STATIC render_process.cpp frame_policy.cpp tree_plugin.cpp builder.cpp views.cpp session.cpp
                                   grade_rule.cpp orbit.cpp)
target_include_directories(rt_preview_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rt_preview_core PUBLIC rt::framework_float rt::imageio glm::glm Threads::Threads
                                      PRIVATE nlohmann_json::nlohmann_json)
# The heat maps count with the grader's comparison (rt::compare, in every checkout); where the
# checkout has the grader (not a handout), the preview reads grader/rubric.json and grades as
# rt-grade does, with rt::grading.
target_link_libraries(rt_preview_core PUBLIC rt::compare)
if(EXISTS ${CMAKE_SOURCE_DIR}/grader/grading.cmake)
  include(${CMAKE_SOURCE_DIR}/grader/grading.cmake)
  target_link_libraries(rt_preview_core PRIVATE rt::grading)
  target_compile_definitions(rt_preview_core PRIVATE RT_PREVIEW_HAVE_GRADER=1)
endif()
rt_warnings(rt_preview_core)

# The render server: the process that runs a tree's code (render_server.cpp).
add_executable(rt-preview-server render_server.cpp)
target_include_directories(rt-preview-server PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rt-preview-server PRIVATE rt::framework_float Threads::Threads ${CMAKE_DL_LIBS})
rt_warnings(rt-preview-server)
set_target_properties(rt-preview-server PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# main() (preview.cpp) and its command line; the controller; the window and the headless runs;
# the overlay and its panel; the GL drawing; the benchmark.
add_executable(rt-preview preview.cpp options.cpp scene_files.cpp controller.cpp window.cpp headless.cpp overlay.cpp
                          interface.cpp canvas.cpp gl_context.cpp gl_program.cpp imgui_gl.cpp bench.cpp)
target_include_directories(rt-preview PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rt-preview PRIVATE rt_preview_core rt_glad glfw PkgConfig::OSMesa PkgConfig::imgui
                                         CLI11::CLI11 Threads::Threads ${CMAKE_DL_LIBS})
target_compile_definitions(rt-preview PRIVATE RT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
rt_warnings(rt-preview)
set_target_properties(rt-preview PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
add_dependencies(rt-preview rt-preview-server)

# The plug-in side of tree_module.h, compiled once per precision and linked into each tree's module
# (rt_add_tree) instead of beside every tree's two files: a --tree build or R compiles those alone.
# One per framework this checkout builds: a handout has the double framework only with RT_DOUBLE.
foreach(precision float double)
  if(NOT TARGET rt::framework_${precision})
    continue()
  endif()
  add_library(rt_tree_module_${precision} OBJECT tree_module.cpp)
  target_include_directories(rt_tree_module_${precision} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
  target_link_libraries(rt_tree_module_${precision} PUBLIC rt::framework_${precision})
  rt_warnings(rt_tree_module_${precision})
  set_target_properties(rt_tree_module_${precision} PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME tree_module_${precision}
                        CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  add_library(rt::tree_module_${precision} ALIAS rt_tree_module_${precision})
  set_property(GLOBAL APPEND PROPERTY RT_EXPORTED_TARGETS rt_tree_module_${precision})
endforeach()

# The trees the preview loads at run time (rt_module_NAME, cmake/RtTree.cmake). The trees are
# defined after the framework, so name them rather than test for the targets.
add_dependencies(rt-preview rt_module_starter)
if(EXISTS ${CMAKE_SOURCE_DIR}/solution/intersect.cpp)
  add_dependencies(rt-preview rt_module_solution rt_module_solution_double)
endif()
