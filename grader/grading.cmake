# The grader's libraries that other parts of the kit link too (the preview, the grader's self-tests):
#   include(${CMAKE_SOURCE_DIR}/grader/grading.cmake)
#   target_link_libraries(rt-preview PRIVATE rt::grading)
# Safe to include more than once.
if(TARGET rt_grading)
  return()
endif()
set(RT_GRADING_DIR ${CMAKE_CURRENT_LIST_DIR}/src)

# The grading: the comparison (rt::compare, the framework's: a handout has it too), the raw
# images a worker writes, the rubric's reader, how a scene's image is scored (scoring.hpp) and the
# kinds of rays the tests ask about (ray_kinds.hpp).
# rt-grade, its self-tests and the preview grade with it.
add_library(rt_grading STATIC ${RT_GRADING_DIR}/compare.cpp ${RT_GRADING_DIR}/rubric.cpp ${RT_GRADING_DIR}/scoring.cpp
                              ${RT_GRADING_DIR}/ray_kinds.cpp ${RT_GRADING_DIR}/vocabulary.cpp)
add_library(rt::grading ALIAS rt_grading)
target_include_directories(rt_grading PUBLIC ${RT_GRADING_DIR})
target_link_libraries(rt_grading PUBLIC rt::compare PRIVATE nlohmann_json::nlohmann_json)
rt_warnings(rt_grading)

# Text from a submission made safe to show, and the lines where two texts differ (the reports; the
# self-tests check both).
add_library(rt_grade_text STATIC ${RT_GRADING_DIR}/text.cpp ${RT_GRADING_DIR}/line_diff.cpp)
add_library(rt::grade_text ALIAS rt_grade_text)
target_include_directories(rt_grade_text PUBLIC ${RT_GRADING_DIR})
target_link_libraries(rt_grade_text PUBLIC rt::framework_float)
rt_warnings(rt_grade_text)

# The accuracy maps (accuracy_map.hpp): a tree's routines on the lab's stability map and error
# against time, judged by the oracle. rt-grade and its tests of the maps link it.
add_library(rt_grade_accuracy STATIC ${RT_GRADING_DIR}/accuracy_map.cpp)
add_library(rt::grade_accuracy ALIAS rt_grade_accuracy)
target_include_directories(rt_grade_accuracy PUBLIC ${RT_GRADING_DIR})
target_link_libraries(rt_grade_accuracy PUBLIC rt::grading rt::framework_float rt::oracle)
rt_warnings(rt_grade_accuracy)
