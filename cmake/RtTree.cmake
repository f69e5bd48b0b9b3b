# rt_add_tree(NAME DIR [PRECISION float|double])
#
# A tree is the files a student edits: DIR/intersect.cpp and DIR/trace.cpp. This makes
#   rt_tree_NAME     a static library of the tree, linked against the framework of that precision
#   rt-render-NAME   the render command for that tree (framework/apps/render.cpp)
# Only the tree's own two files are compiled here; everything else comes prebuilt.
function(rt_add_tree NAME DIR)
  cmake_parse_arguments(ARG "" "PRECISION" "" ${ARGN})
  if(NOT ARG_PRECISION)
    if(RT_DOUBLE)
      set(ARG_PRECISION double)
    else()
      set(ARG_PRECISION float)
    endif()
  endif()
  foreach(f intersect.cpp trace.cpp)
    if(NOT EXISTS ${DIR}/${f})
      message(FATAL_ERROR "tree '${NAME}': ${DIR}/${f} is missing (a tree holds intersect.cpp and trace.cpp)")
    endif()
  endforeach()
  add_library(rt_tree_${NAME} STATIC ${DIR}/intersect.cpp ${DIR}/trace.cpp)
  # trace.cpp gets rt/trace.hpp whichever header it includes: a trace.cpp of an earlier handout
  # includes rt/student.hpp alone, which held the scene then, and must still compile.
  set_property(SOURCE ${DIR}/trace.cpp APPEND PROPERTY COMPILE_OPTIONS "-include;rt/trace.hpp")
  target_link_libraries(rt_tree_${NAME} PUBLIC rt::framework_${ARG_PRECISION})
  # Student code: warnings on, but an unused parameter in a stub is expected.
  target_compile_options(rt_tree_${NAME} PRIVATE -Wall -Wextra -Wno-unused-parameter)
  set_target_properties(rt_tree_${NAME} PROPERTIES RT_PRECISION ${ARG_PRECISION})

  add_executable(rt-render-${NAME} ${RT_FRAMEWORK_SOURCE_DIR}/apps/render_entry.cpp)
  target_link_libraries(rt-render-${NAME} PRIVATE rt::render_app_${ARG_PRECISION} rt_tree_${NAME})
  # The tree's calls of its intersection routines go through framework/apps/render_watch.cpp,
  # which records them for the render's crash and time-limit reports.
  target_link_options(rt-render-${NAME} PRIVATE
    -Wl,--wrap=_ZN2rt15intersectSphereERKNS_3RayERKNS_6SphereE
    -Wl,--wrap=_ZN2rt17intersectTriangleERKNS_3RayERKNS_8TriangleE)

  # --- The preview's plug-in of this tree (framework/apps/preview/tree_module.h) ---
  # rt_module_NAME: the same two files built into rt-tree-NAME.so, exporting only rtTreeModule(),
  # so that the preview can hold a student's tree and the solution in one process and load a
  # rebuilt tree again. Not part of `all`: only what asks for it (the preview) builds it.
  # The plug-in side (framework/apps/preview/tree_module.cpp) comes prebuilt with the preview.
  if(TARGET rt::tree_module_${ARG_PRECISION})
    add_library(rt_module_${NAME} MODULE EXCLUDE_FROM_ALL ${DIR}/intersect.cpp ${DIR}/trace.cpp)
    target_link_libraries(rt_module_${NAME} PRIVATE rt::tree_module_${ARG_PRECISION})
    target_compile_options(rt_module_${NAME} PRIVATE -Wall -Wextra -Wno-unused-parameter)
    # The framework inside is a static library: keep its symbols out of the module's exports too.
    # The tree's calls of its intersection routines go through tree_module.cpp, which records
    # them for the preview's crash and hang reports.
    target_link_options(rt_module_${NAME} PRIVATE -Wl,--exclude-libs,ALL
      -Wl,--wrap=_ZN2rt15intersectSphereERKNS_3RayERKNS_6SphereE
      -Wl,--wrap=_ZN2rt17intersectTriangleERKNS_3RayERKNS_8TriangleE)
    set_target_properties(rt_module_${NAME} PROPERTIES PREFIX "" OUTPUT_NAME rt-tree-${NAME}
      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR} CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  endif()
endfunction()

# Writes rt-framework-targets.cmake into the build folder: a separate CMake project (cmake/tree,
# used by ./rt render --tree PATH and by the grader) includes it to build one tree against this
# framework without compiling the framework again.
function(rt_export_framework)
  get_property(targets GLOBAL PROPERTY RT_EXPORTED_TARGETS)
  export(TARGETS ${targets} NAMESPACE rt:: FILE ${CMAKE_BINARY_DIR}/rt-framework-targets.cmake)
  file(WRITE ${CMAKE_BINARY_DIR}/rt-framework-config.cmake
    "set(RT_FRAMEWORK_SOURCE_DIR \"${RT_FRAMEWORK_SOURCE_DIR}\")\n"
    "set(RT_SOURCE_DIR \"${CMAKE_SOURCE_DIR}\")\n"
    "include(\"${CMAKE_SOURCE_DIR}/cmake/RtDependencies.cmake\")\n"
    "include(\"${CMAKE_BINARY_DIR}/rt-framework-targets.cmake\")\n"
    "include(\"${CMAKE_SOURCE_DIR}/cmake/RtTree.cmake\")\n")
endfunction()
