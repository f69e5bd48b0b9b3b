# The speed-versus-accuracy lab: the intersection variants (header only, templated on the
# scalar type), the bench that measures them (rt-bench, run by ./rt bench) and their tests.
# Embree is the bar the framework's BVH is timed against: Embree 4 where the system has it (Debian
# 13, Ubuntu 24.04), else Embree 3 (Debian 12, Ubuntu 22.04). Both name their target `embree`.
find_package(embree 4 CONFIG QUIET)
if(NOT embree_FOUND)
  find_package(embree 3 CONFIG REQUIRED)
endif()
string(REGEX MATCH "^[0-9]+" RT_EMBREE_MAJOR "${embree_VERSION}")
message(STATUS "The lab's Embree: ${embree_VERSION}")

# The variants and the stability sweeps, for the bench and the tests.
add_library(rt_lab INTERFACE)
add_library(rt::lab ALIAS rt_lab)
target_include_directories(rt_lab INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rt_lab INTERFACE rt::framework_float rt::oracle)

# The driver (bench.cpp) and one file per experiment (experiments/).
add_executable(rt-bench bench.cpp
  experiments/common.cpp experiments/table.cpp experiments/random_rays.cpp experiments/stability_map.cpp
  experiments/cracks.cpp experiments/scenes.cpp experiments/mesh_sizes.cpp experiments/summary.cpp
  scene_trace.cpp embree_scene.cpp)
target_link_libraries(rt-bench PRIVATE rt::lab rt::imageio embree CLI11::CLI11)
set_source_files_properties(embree_scene.cpp PROPERTIES COMPILE_DEFINITIONS RT_EMBREE_MAJOR=${RT_EMBREE_MAJOR})
target_compile_definitions(rt-bench PRIVATE
  RT_LAB_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  RT_LAB_SCENES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../scenes")
rt_warnings(rt-bench)
# ./rt bench runs the binary from the top of the build folder.
set_target_properties(rt-bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

if(RT_BUILD_TESTS)
  add_subdirectory(tests)
endif()
