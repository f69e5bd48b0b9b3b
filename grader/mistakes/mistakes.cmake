# The mistakes catalogue's code, for whoever needs it (rt-grade, the grader tests):
#   include(${CMAKE_SOURCE_DIR}/grader/mistakes/mistakes.cmake)
#   target_link_libraries(rt-grade PRIVATE rt::mistakes)
# Safe to include more than once. Also makes rt-mistakes (list / write the trees) at the top of the build.
if(TARGET rt_mistakes)
  return()
endif()
set(RT_MISTAKES_DIR ${CMAKE_CURRENT_LIST_DIR})
add_library(rt_mistakes STATIC ${RT_MISTAKES_DIR}/mistakes.cpp)
add_library(rt::mistakes ALIAS rt_mistakes)
target_include_directories(rt_mistakes PUBLIC ${RT_MISTAKES_DIR})
target_link_libraries(rt_mistakes PRIVATE nlohmann_json::nlohmann_json)
target_include_directories(rt_mistakes PRIVATE ${RT_FRAMEWORK_SOURCE_DIR}/include)  # rt/files.hpp
target_compile_options(rt_mistakes PRIVATE -Wall -Wextra)

add_executable(rt-mistakes ${RT_MISTAKES_DIR}/main.cpp)
target_link_libraries(rt-mistakes PRIVATE rt_mistakes)
set_target_properties(rt-mistakes PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
