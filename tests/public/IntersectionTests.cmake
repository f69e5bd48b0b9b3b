# rt_add_intersection_tests(TARGET TREE_LIBRARY SOURCES...)
# A Catch2 test binary of the given test sources linked against one tree's library. It links no
# OpenImageIO, so each test process starts fast.
include(RtCatch2)

file(GLOB RT_PUBLIC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/*.cpp)

function(rt_add_intersection_tests TARGET TREE_LIBRARY)
  add_executable(${TARGET} ${ARGN})
  target_link_libraries(${TARGET} PRIVATE ${TREE_LIBRARY})
  rt_link_catch2(${TARGET})
  target_include_directories(${TARGET} PRIVATE ${CMAKE_CURRENT_FUNCTION_LIST_DIR})
  set_target_properties(${TARGET} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endfunction()
