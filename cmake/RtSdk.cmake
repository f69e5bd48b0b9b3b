# rt_export_sdk(): the framework SDK, BUILD/sdk: the public headers, the framework and worker
# libraries in both precisions, a CMake file of imported targets, and the project that builds a
# tree's grading worker (grader/sdk). The grader shows a submission's compiler this folder and
# the system, nothing else of the kit; it is relocatable (the grader copies it per grading).
function(rt_export_sdk)
  set(sdk ${CMAKE_BINARY_DIR}/sdk)
  set(libs rt_framework_float rt_framework_double rt_grade_worker_float rt_grade_worker_double)
  # How this compiler links threads, as the kit's own configure found it: a tree's configure then
  # need not find out again (FindThreads' test compiles are a third of it).
  get_target_property(threads_link Threads::Threads INTERFACE_LINK_LIBRARIES)
  get_target_property(threads_options Threads::Threads INTERFACE_COMPILE_OPTIONS)
  foreach(v threads_link threads_options)
    if(NOT ${v})
      set(${v} "")
    endif()
  endforeach()
  file(WRITE ${sdk}/rt-sdk-config.cmake "# Imported targets of the framework SDK; paths are relative to this file.
if(NOT TARGET Threads::Threads)
  add_library(Threads::Threads INTERFACE IMPORTED)
  set_target_properties(Threads::Threads PROPERTIES INTERFACE_LINK_LIBRARIES \"${threads_link}\"
                                                  INTERFACE_COMPILE_OPTIONS \"${threads_options}\")
endif()
")
  file(APPEND ${sdk}/rt-sdk-config.cmake [=[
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
  # The student contract precompiled (GCC): most of an intersect.cpp's compile is parsing
  # rt/student.hpp (GLM, the standard library). The tree's project includes it first with the flags
  # it was made with (its Release build's), and GCC uses it, or quietly parses the header where it
  # does not apply (another compiler, the double build). Same object code. A submission's own
  # trace.cpp parses rt/trace.hpp (the scene, the BVH's intrinsics) after it; the kit's trace.cpp
  # is not compiled again (the solution's object of it is linked).
  set(pch_deps)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    file(GLOB headers CONFIGURE_DEPENDS ${RT_FRAMEWORK_SOURCE_DIR}/include/rt/*.hpp)
    file(WRITE ${sdk}/pch/student.hpp "#include \"rt/student.hpp\"\n")
    # Its depfile lists every header it read, the system's too: an update of the C or C++
    # library's headers (a security update of libc6-dev) makes it again, and the grader refuses a
    # header older than one of them (a stale one fails every compile, which is never the student's).
    add_custom_command(OUTPUT ${sdk}/pch/student.hpp.gch
      COMMAND ${CMAKE_CXX_COMPILER} -x c++-header -O3 -DNDEBUG -std=c++17
              -isystem ${RT_FRAMEWORK_SOURCE_DIR}/include ${sdk}/pch/student.hpp -o ${sdk}/pch/student.hpp.gch
              -MD -MF ${sdk}/pch/student.hpp.gch.d
      DEPFILE ${sdk}/pch/student.hpp.gch.d
      DEPENDS ${headers}
      COMMENT "Precompiling rt/student.hpp for the trees' builds"
      VERBATIM)
    set(pch_deps ${sdk}/pch/student.hpp.gch)
  endif()
  add_custom_target(rt-sdk ALL
    DEPENDS ${pch_deps}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${sdk}/lib ${sdk}/tree
    COMMAND ${CMAKE_COMMAND} -E copy_directory ${RT_FRAMEWORK_SOURCE_DIR}/include ${sdk}/include
    ${copies}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_SOURCE_DIR}/grader/sdk/CMakeLists.txt
            ${CMAKE_SOURCE_DIR}/grader/sdk/worker_entry.cpp ${sdk}/tree/
    COMMENT "Exporting the framework SDK to ${sdk}"
    VERBATIM)
  add_dependencies(rt-sdk ${libs})
endfunction()
