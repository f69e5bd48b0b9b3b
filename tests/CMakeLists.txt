# The project's own tests: the framework, the trees, the reference images.
include(RtCatch2)

# Framework tests that need a working tree use the solution; a handout has none and skips them.
if(RT_HAVE_SOLUTION)
  add_executable(rt-framework-tests
    test_scene_loader.cpp test_camera.cpp test_schedule.cpp test_image_io.cpp test_references.cpp)
  target_link_libraries(rt-framework-tests PRIVATE rt_tree_solution rt::imageio)
  rt_link_catch2(rt-framework-tests)
  target_compile_definitions(rt-framework-tests PRIVATE RT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  catch_discover_tests(rt-framework-tests PROPERTIES LABELS "framework")

  # The BVH against brute force: as the kit builds it (SSE where there is SSE2), with the fallback
  # walk that machines without SSE2 get, in double, and with AVX where this machine runs it. One
  # label, "framework.bvh" (catch_discover_tests passes one value per property): ctest -L framework
  # and -L bvh both pick it.
  set(bvh_variants simd scalar double)
  include(CheckCXXSourceRuns)
  set(CMAKE_REQUIRED_FLAGS -mavx)
  check_cxx_source_runs("int main() { return __builtin_cpu_supports(\"avx\") ? 0 : 1; }" RT_HOST_RUNS_AVX)
  unset(CMAKE_REQUIRED_FLAGS)
  if(RT_HOST_RUNS_AVX)
    list(APPEND bvh_variants avx)
  endif()
  foreach(variant IN LISTS bvh_variants)
    set(tree solution)
    if(variant STREQUAL "double")
      set(tree solution_double)
    endif()
    add_executable(rt-bvh-tests-${variant} test_bvh.cpp)
    target_link_libraries(rt-bvh-tests-${variant} PRIVATE rt_tree_${tree})
    rt_link_catch2(rt-bvh-tests-${variant})
    target_compile_definitions(rt-bvh-tests-${variant} PRIVATE RT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    if(variant STREQUAL "scalar")
      target_compile_definitions(rt-bvh-tests-${variant} PRIVATE RT_BVH_SCALAR)
    elseif(variant STREQUAL "avx")
      target_compile_options(rt-bvh-tests-${variant} PRIVATE -mavx)
    endif()
    rt_warnings(rt-bvh-tests-${variant})
    catch_discover_tests(rt-bvh-tests-${variant} TEST_PREFIX "bvh ${variant}: " PROPERTIES LABELS "framework.bvh")
  endforeach()

  add_test(NAME "starter is in sync with solution"
           COMMAND rt-make-starter ${CMAKE_SOURCE_DIR}/solution ${CMAKE_SOURCE_DIR}/starter --check)
  set_tests_properties("starter is in sync with solution" PROPERTIES LABELS "framework")
endif()

# What a student's intersect.cpp includes (rt/student.hpp) reads nothing of the BVH.
get_target_property(rt_glm_includes glm::glm INTERFACE_INCLUDE_DIRECTORIES)
if(NOT rt_glm_includes)
  set(rt_glm_includes "")
endif()
# The compiler's own folders stay out: -isystem /usr/include breaks the C++ library's #include_next.
list(REMOVE_ITEM rt_glm_includes ${CMAKE_CXX_IMPLICIT_INCLUDE_DIRECTORIES})
add_test(NAME "framework: rt/student.hpp includes nothing of the BVH"
         COMMAND ${CMAKE_COMMAND} -DCXX=${CMAKE_CXX_COMPILER} -DINCLUDE=${CMAKE_SOURCE_DIR}/framework/include
                 "-DEXTRA_INCLUDES=${rt_glm_includes}" -P ${CMAKE_CURRENT_SOURCE_DIR}/student_header.cmake)
set_tests_properties("framework: rt/student.hpp includes nothing of the BVH" PROPERTIES LABELS "framework")

# The starter as handed out: it builds, and renders every scene as background without crashing.
add_executable(rt-starter-tests test_starter.cpp)
target_link_libraries(rt-starter-tests PRIVATE rt_tree_starter)
rt_link_catch2(rt-starter-tests)
target_compile_definitions(rt-starter-tests PRIVATE RT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
catch_discover_tests(rt-starter-tests PROPERTIES LABELS "framework")

if(RT_BUILD_PREVIEW AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/preview/CMakeLists.txt)
  add_subdirectory(preview)
endif()
if(RT_BUILD_GRADER AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/grader/CMakeLists.txt)
  add_subdirectory(grader)
endif()

# The mistakes' "scenes" (grader/mistakes/) and the instructor guide's table of which scenes each
# mistake changes, as rt-catalogue measures them now: fails naming what is stale (./rt catalogue
# rewrites them). Renders are cached in the build by content; a cold build builds every mistake.
if(TARGET rt-catalogue)
  set(name "catalogue: the mistakes' scenes and the instructor guide's table are as measured (./rt catalogue --check)")
  add_test(NAME "${name}" COMMAND rt-catalogue --root ${CMAKE_SOURCE_DIR} --build ${CMAKE_BINARY_DIR} --check --jobs 2)
  set_tests_properties("${name}" PROPERTIES LABELS "catalogue" PROCESSORS 2 TIMEOUT 900)
endif()
