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

add_executable(rt-preview
  preview.cpp session.cpp canvas.cpp gl_context.cpp tree_plugin.cpp render_job.cpp orbit.cpp bench.cpp)
target_include_directories(rt-preview PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rt-preview PRIVATE rt::framework_float rt::imageio rt_glad glfw PkgConfig::OSMesa
                                         CLI11::CLI11 Threads::Threads ${CMAKE_DL_LIBS})
target_compile_definitions(rt-preview PRIVATE RT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
rt_warnings(rt-preview)
set_target_properties(rt-preview PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# The trees the preview loads at run time (rt_module_NAME, cmake/RtTree.cmake). The trees are
# defined after the framework, so name them rather than test for the targets.
add_dependencies(rt-preview rt_module_starter)
if(EXISTS ${CMAKE_SOURCE_DIR}/solution/intersect.cpp)
  add_dependencies(rt-preview rt_module_solution)
endif()
