# The grader: rt-grade builds a submission against the framework SDK (BUILD/sdk), renders and
# queries it in sandboxed children, compares with the solution rendered in the same run, scores
# by grader/rubric.json and writes the reports. See docs/grading.md.
include(RtCatch2)

# The worker's code, in both precisions, exported in the framework SDK so that a tree's build
# (grader/sdk/CMakeLists.txt) compiles only the tree and a one-line entry.
foreach(precision float double)
  add_library(rt_grade_worker_${precision} STATIC src/worker.cpp)
  target_link_libraries(rt_grade_worker_${precision} PUBLIC rt::framework_${precision})
  rt_warnings(rt_grade_worker_${precision})
  set_target_properties(rt_grade_worker_${precision} PROPERTIES EXPORT_NAME grade_worker_${precision})
  set_property(GLOBAL APPEND PROPERTY RT_EXPORTED_TARGETS rt_grade_worker_${precision})
endforeach()

# The intersection tests the grader runs: public (tests/public) and hidden (grader/hidden/tests).
# They are compiled into rt-grade itself, against src/remote.cpp, which answers intersectSphere
# and intersectTriangle by asking the submission's worker: the assertions run in the grader.
file(GLOB RT_GRADE_PUBLIC_TESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/public/*.cpp)
file(GLOB RT_GRADE_HIDDEN_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hidden/tests/*.cpp)
# Catch2's runner is compiled into unit_tests.cpp; its signal handlers are off (crashes happen in
# the workers, never in the grader).
add_library(rt_grade_catch INTERFACE)
target_link_libraries(rt_grade_catch INTERFACE Catch2::Catch2)
target_compile_definitions(rt_grade_catch INTERFACE CATCH_CONFIG_NO_POSIX_SIGNALS RT_CATCH2_MAJOR=${RT_CATCH2_MAJOR})

# rt::grading (the comparison, the rubric, the scoring) and rt::grade_text.
include(${CMAKE_CURRENT_SOURCE_DIR}/grading.cmake)

set(RT_GRADE_HAVE_MISTAKES OFF)
if(EXISTS ${CMAKE_SOURCE_DIR}/grader/mistakes/mistakes.cpp)
  include(${CMAKE_SOURCE_DIR}/grader/mistakes/mistakes.cmake)
  set(RT_GRADE_HAVE_MISTAKES ON)
endif()

add_executable(rt-grade
  src/main.cpp src/sandbox.cpp src/build.cpp src/run.cpp src/remote.cpp
  src/unit_tests.cpp src/differential.cpp src/account.cpp src/scenes.cpp src/diagnosis.cpp src/report.cpp
  src/grade.cpp src/stage_prepare.cpp src/stage_build.cpp src/stage_scenes.cpp src/stage_tests.cpp
  src/stage_speed.cpp src/stage_totals.cpp src/stage_diagnosis.cpp src/accuracy_run.cpp
  ${RT_GRADE_PUBLIC_TESTS} ${RT_GRADE_HIDDEN_TESTS})
target_include_directories(rt-grade PRIVATE src ${CMAKE_SOURCE_DIR}/tests/public)
target_link_libraries(rt-grade PRIVATE rt::grading rt::grade_text rt::grade_accuracy rt::framework_float rt::imageio rt::oracle rt_grade_catch nlohmann_json::nlohmann_json CLI11::CLI11)
if(RT_GRADE_HAVE_MISTAKES)
  target_link_libraries(rt-grade PRIVATE rt::mistakes)
  target_compile_definitions(rt-grade PRIVATE RT_GRADE_HAVE_MISTAKES)
endif()
# RT_GRADE_CXX: the compiler of the SDK's libraries and precompiled header, which builds every tree.
target_compile_definitions(rt-grade PRIVATE
  RT_GRADE_SOURCE_DIR="${CMAKE_SOURCE_DIR}" RT_GRADE_FRAMEWORK_BUILD="${CMAKE_BINARY_DIR}"
  RT_GRADE_CXX="${CMAKE_CXX_COMPILER}")
rt_warnings(rt-grade)
set_target_properties(rt-grade PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
add_dependencies(rt-grade rt_grade_worker_float rt_grade_worker_double rt_framework_double rt_imageio)
# Catch2's runner and the test cases only ask the worker and compare its answers, and run as fast
# at -O1, which compiles them in two thirds of the time: they are the slowest files of the build
# that Gradescope's setup.sh makes (g++ 11: unit_tests.cpp takes 17 s of CPU at -O3, 12 s at -O1).
set_source_files_properties(src/unit_tests.cpp ${RT_GRADE_PUBLIC_TESTS} ${RT_GRADE_HIDDEN_TESTS}
                            PROPERTIES COMPILE_OPTIONS -O1)
