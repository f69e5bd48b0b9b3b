# rt_export_sdk(): the framework SDK, BUILD/sdk: the public headers, the framework and worker
# libraries in both precisions, a CMake file of imported targets, and the project that builds a
# tree's grading worker (grader/sdk). The grader shows a submission's compiler this folder and
# the system, nothing else of the kit; it is relocatable (the grader copies it per grading).
function(rt_export_sdk)
  set(sdk ${CMAKE_BINARY_DIR}/sdk)
  set(libs rt_framework_float rt_framework_double rt_grade_worker_float rt_grade_worker_double)
  file(WRITE ${sdk}/rt-sdk-config.cmake [=[
# Imported targets of the framework SDK; paths are relative to this file.
find_package(Threads REQUIRED)
find_package(glm CONFIG REQUIRED)
find_package(tinyobjloader CONFIG REQUIRED)
set(_rt_sdk ${CMAKE_CURRENT_LIST_DIR})
foreach(_rt_precision float double)
  add_library(rt::framework_${_rt_precision} STATIC IMPORTED)
  set_target_properties(rt::framework_${_rt_precision} PROPERTIES
    IMPORTED_LOCATION ${_rt_sdk}/lib/librt_framework_${_rt_precision}.a
    INTERFACE_INCLUDE_DIRECTORIES ${_rt_sdk}/include
    INTERFACE_LINK_LIBRARIES "glm::glm;Threads::Threads;tinyobjloader::tinyobjloader")
  add_library(rt::grade_worker_${_rt_precision} STATIC IMPORTED)
  set_target_properties(rt::grade_worker_${_rt_precision} PROPERTIES
    IMPORTED_LOCATION ${_rt_sdk}/lib/librt_grade_worker_${_rt_precision}.a
    INTERFACE_LINK_LIBRARIES rt::framework_${_rt_precision})
endforeach()
set_property(TARGET rt::framework_double APPEND PROPERTY INTERFACE_COMPILE_DEFINITIONS RT_REAL_DOUBLE)
]=])
  set(copies)
  foreach(lib ${libs})
    list(APPEND copies COMMAND ${CMAKE_COMMAND} -E copy_if_different $<TARGET_FILE:${lib}> ${sdk}/lib/)
  endforeach()
  add_custom_target(rt-sdk ALL
    COMMAND ${CMAKE_COMMAND} -E make_directory ${sdk}/lib ${sdk}/tree
    COMMAND ${CMAKE_COMMAND} -E copy_directory ${RT_FRAMEWORK_SOURCE_DIR}/include ${sdk}/include
    ${copies}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_SOURCE_DIR}/grader/sdk/CMakeLists.txt
            ${CMAKE_SOURCE_DIR}/grader/sdk/worker_entry.cpp ${sdk}/tree/
    COMMENT "Exporting the framework SDK to ${sdk}"
    VERBATIM)
  add_dependencies(rt-sdk ${libs})
endfunction()
