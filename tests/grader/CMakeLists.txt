# The grader's own tests (label "grader"): the image comparison and the rubric, rt-grade end to end
# on the solution and the starter, the mistakes catalogue, the calibration trees, the hostile
# fixtures graded by rt-grade, and the Gradescope/handout packages.
include(RtCatch2)
find_package(Python3 REQUIRED COMPONENTS Interpreter)
include(${CMAKE_SOURCE_DIR}/grader/mistakes/mistakes.cmake)

if(EXISTS ${CMAKE_SOURCE_DIR}/grader/CMakeLists.txt)
  include(${CMAKE_SOURCE_DIR}/grader/grading.cmake)
  add_executable(rt-grade-selftest test_compare.cpp test_rubric.cpp test_text.cpp test_line_diff.cpp)
  target_link_libraries(rt-grade-selftest PRIVATE rt::grading rt::grade_text rt::framework_float nlohmann_json::nlohmann_json)
  rt_link_catch2(rt-grade-selftest)
  target_compile_definitions(rt-grade-selftest PRIVATE RT_GRADE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                                       RT_GRADE_TEST_DIR="${CMAKE_CURRENT_BINARY_DIR}")
  catch_discover_tests(rt-grade-selftest TEST_PREFIX "grader.core: " PROPERTIES LABELS grader.unit)
  if(RT_HAVE_SOLUTION)
    # The accuracy maps (grader/src/accuracy_map.cpp) with the solution's routines in process.
    add_executable(rt-grade-accuracy-tests test_accuracy_map.cpp)
    target_link_libraries(rt-grade-accuracy-tests PRIVATE rt::grade_accuracy rt_tree_solution)
    rt_link_catch2(rt-grade-accuracy-tests)
    catch_discover_tests(rt-grade-accuracy-tests TEST_PREFIX "grader.core: " PROPERTIES LABELS grader.unit)
    # The lab (added after tests/) writes it in its bench test.
    if(RT_BUILD_LAB AND EXISTS ${CMAKE_SOURCE_DIR}/lab/CMakeLists.txt)
      set(name "grader.core: readLabAccuracy reads the accuracy.csv of the lab's rt-bench --quick")
      add_test(NAME "${name}" COMMAND rt-grade-accuracy-tests "[lab-output]")
      set_tests_properties("${name}" PROPERTIES LABELS "lab" FIXTURES_REQUIRED lab_bench_quick
                           ENVIRONMENT RT_LAB_ACCURACY_CSV=${CMAKE_BINARY_DIR}/lab/tests/bench-quick/accuracy.csv)
    endif()
    # rt-grade is defined later (grader/ comes after tests/ in the top-level CMakeLists): a
    # generator expression finds it all the same.
    add_test(NAME "grader.core: rt-grade solution scores full marks, starter zero, results.json has Gradescope's fields"
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_grades.py
                     --rt-grade $<TARGET_FILE:rt-grade> --root ${CMAKE_SOURCE_DIR} --work ${CMAKE_CURRENT_BINARY_DIR}/selftest)
    set_tests_properties("grader.core: rt-grade solution scores full marks, starter zero, results.json has Gradescope's fields"
                         PROPERTIES LABELS grader TIMEOUT 600 RUN_SERIAL ON)
  endif()
endif()

add_executable(rt-test-mistakes test_mistakes.cpp)
target_link_libraries(rt-test-mistakes PRIVATE rt::mistakes)
rt_link_catch2(rt-test-mistakes)
target_include_directories(rt-test-mistakes PRIVATE ${RT_FRAMEWORK_SOURCE_DIR}/include)  # rt/files.hpp
catch_discover_tests(rt-test-mistakes TEST_PREFIX "grader.mistakes: " PROPERTIES LABELS grader.unit)

# The preview's grade of each public scene is rt-grade's (the scene's image score before the hold
# to its variation), for every catalogued mistake and the solution.
if(RT_HAVE_SOLUTION AND EXISTS ${CMAKE_SOURCE_DIR}/grader/CMakeLists.txt AND TARGET rt-preview)
  set(name "grader.preview: rt-preview --grade gives every mistake and the solution rt-grade's score on every public scene")
  add_test(NAME "${name}"
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_preview_grades.py
                   --root ${CMAKE_SOURCE_DIR} --rt-grade ${CMAKE_BINARY_DIR}/rt-grade --rt-preview $<TARGET_FILE:rt-preview>
                   --mistakes-bin $<TARGET_FILE:rt-mistakes> --work ${CMAKE_CURRENT_BINARY_DIR}/preview-grades)
  set_tests_properties("${name}" PROPERTIES LABELS "grader;preview" TIMEOUT 600 PROCESSORS 2)
endif()

# Every catalogued mistake applies to today's solution and compiles in double (the gradings below
# build each in float).
if(RT_HAVE_SOLUTION)
add_test(NAME "grader.mistakes: every mistake materialises and compiles in double"
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_trees.py
                 --root ${CMAKE_SOURCE_DIR} --mistakes-bin $<TARGET_FILE:rt-mistakes>
                 --cxx ${CMAKE_CXX_COMPILER} --work ${CMAKE_CURRENT_BINARY_DIR}/trees)
# It compiles two trees at a time: both cores of a ctest -j2.
set_tests_properties("grader.mistakes: every mistake materialises and compiles in double" PROPERTIES LABELS grader TIMEOUT 900 PROCESSORS 2)
endif()

# Trees graded by rt-grade exactly as a user runs it (grade_trees.py says what each must get).
# rt-grade is defined later (grader/ comes after tests/ in the top-level CMakeLists): refer to it by path.
# Every fixture, mistake and calibration tree is graded: about 4.5 minutes of the suite on an idle
# 2-core machine (measured with ctest -j2 -L grader). -DRT_GRADER_FULL_TESTS=OFF grades a few trees
# of each set, for a quicker loop while working on the grader.
option(RT_GRADER_FULL_TESTS "Grade every fixture, mistake and calibration tree in the test suite" ON)
if(EXISTS ${CMAKE_SOURCE_DIR}/grader/CMakeLists.txt AND RT_HAVE_SOLUTION)
  set(quick_fixtures crash_in_triangle does_not_compile fake_output writes_outside two_bugs does_nothing
                     steals_solution_incbin leaves_daemon)
  set(quick_mistakes farther_root d_wrong_sign)
  set(quick_calibration stable_moller_trumbore slides_literal)
  set(quick_bugs sphere_inside_misses trace_normal_not_normalised)
  # The hostile fixtures (expect.json: "hostile") again, forced into the fallback isolation and
  # graded by an ordinary user (rt-grade-tester, made when the suite runs as root).
  set(quick_fallback steals_solution_include leaves_daemon)
  set(quick_user plants_links)
  set(title_fixtures "rt-grade gives %s the points they deserve, and nothing outside --out changes")
  set(title_mistakes "rt-grade gives %s the points they deserve, within 0.5 point over 5 seeds")
  set(title_calibration "rt-grade gives %s the points they deserve, within 0.5 point over 5 seeds")
  set(title_bugs "rt-grade takes %s with a bug outside the catalogue points only where its routine is wrong, and names the routine and the rays it gets wrong")
  set(title_fallback "under --isolation fallback, rt-grade gives %s of the hostile fixtures whose defence differs there their points, and nothing outside --out changes")
  set(title_user "graded by an ordinary user, rt-grade gives %s of the hostile fixtures whose defence differs then their points, and nothing outside --out changes")
  # Trees graded at once: four, on two cores. Two at a time leave the cores idle part of the time
  # (a grading's children start and end one after another); four keep them busy: eight gradings
  # of the solution took 44.5 s two at a time and 36.7 s four at a time at load 1.5, and at idle
  # 33.5 s four and 33 s eight at a time. The limits on a submission are on CPU time, or generous
  # enough (a query's second) that a loaded machine does not reach them.
  set(grade_jobs 4)
  foreach(set fixtures mistakes bugs calibration fallback user)
    set(only)
    set(what "a few trees")
    if(NOT RT_GRADER_FULL_TESTS)
      foreach(name ${quick_${set}})
        list(APPEND only --only ${name})
      endforeach()
    else()
      set(what "every tree")
    endif()
    set(graded ${set})
    set(variant)
    if(set STREQUAL "fallback" OR set STREQUAL "user")
      set(graded fixtures)
      set(variant --variant ${set})
    elseif(set STREQUAL "mistakes" OR set STREQUAL "calibration")
      # The trees whose points sit between zero and full, where a seed could tip a grade: each is
      # graded in full for its first seed, then on what a seed changes alone (variations and random
      # rays) for four more, and its points may spread by half a point at most. The fixtures'
      # broken programs lose or keep their points by how they fail.
      set(variant --seeds 5)
    endif()
    string(REPLACE "%s" "${what}" title "${title_${set}}")
    set(name "grader.${set}: ${title}")
    add_test(NAME "${name}"
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/grade_trees.py ${graded} ${only} ${variant}
                     --root ${CMAKE_SOURCE_DIR} --rt-grade ${CMAKE_BINARY_DIR}/rt-grade
                     --mistakes-bin $<TARGET_FILE:rt-mistakes> --work ${CMAKE_CURRENT_BINARY_DIR}/graded/${set} --jobs ${grade_jobs})
    # Each takes both cores of a ctest -j2 (PROCESSORS 2). 77: no ordinary user can be had here
    # (said why).
    set_tests_properties("${name}" PROPERTIES LABELS grader TIMEOUT 1200 PROCESSORS 2 SKIP_RETURN_CODE 77)
  endforeach()
endif()

# The quick loop's gradings (./rt test --quick, label grader.quick): one mistake, graded and held to
# the scenes it lists (a new scene that changes what it loses shows here), and one calibration tree
# that must keep full marks, one seed each. One core each: the two run side by side.
if(EXISTS ${CMAKE_SOURCE_DIR}/grader/CMakeLists.txt AND RT_HAVE_SOLUTION)
  foreach(entry "mistakes:farther_root:the mistake %s the points it deserves, losing them on the scenes it lists"
                "calibration:stable_moller_trumbore:the calibration tree %s full marks")
    string(REPLACE ":" ";" parts "${entry}")
    list(GET parts 0 set)
    list(GET parts 1 tree)
    list(GET parts 2 what)
    string(REPLACE "%s" "${tree}" what "${what}")
    set(name "grader.quick: rt-grade gives ${what}")
    add_test(NAME "${name}"
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/grade_trees.py ${set} --only ${tree}
                     --root ${CMAKE_SOURCE_DIR} --rt-grade ${CMAKE_BINARY_DIR}/rt-grade
                     --mistakes-bin $<TARGET_FILE:rt-mistakes> --work ${CMAKE_CURRENT_BINARY_DIR}/graded/quick-${set} --jobs 1)
    set_tests_properties("${name}" PROPERTIES LABELS grader.quick TIMEOUT 600)
  endforeach()
endif()

# The sandbox through every bubblewrap its users have, side by side with the system's own: each
# version Debian's registry offers this system (Debian 12: 0.8.0 and its security update 0.12.0,
# fetched with apt-get download and unpacked), and a shim that refuses --size as bubblewrap before
# 0.7 does (Ubuntu 22.04, Gradescope's image). Each grades, with --isolation namespaces, the
# fixtures whose defence is the mount layout, the process cap or the exit status through
# bubblewrap. 77: that bubblewrap cannot be had here (said why).
if(EXISTS ${CMAKE_SOURCE_DIR}/grader/CMakeLists.txt AND RT_HAVE_SOLUTION)
  execute_process(COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/bubblewraps.py versions
                  OUTPUT_VARIABLE bwrap_versions RESULT_VARIABLE bwrap_listed OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(bwrap_specs nosize)
  if(bwrap_listed EQUAL 0)
    string(REPLACE "\n" ";" bwrap_versions "${bwrap_versions}")
    foreach(version ${bwrap_versions})
      list(APPEND bwrap_specs "deb:${version}")
    endforeach()
  endif()
  set(bwrap_fixtures --only writes_outside --only plants_links --only forks_without_end --only crash_in_triangle
                     --only steals_solution_include --only prints_hidden_scenes)
  foreach(spec ${bwrap_specs})
    string(REGEX REPLACE "[^A-Za-z0-9.]+" "-" tag "${spec}")
    if(spec STREQUAL "nosize")
      set(what "a bubblewrap without --size (as before 0.7)")
    else()
      string(REPLACE "deb:" "" version "${spec}")
      set(what "bubblewrap ${version} unpacked from the registry")
    endif()
    set(name "grader.bubblewrap: through ${what}, rt-grade gives the sandbox's fixtures their points")
    add_test(NAME "${name}"
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/grade_trees.py fixtures ${bwrap_fixtures}
                     --variant bwrap --bubblewrap ${spec} --bubblewrap-cache ${CMAKE_CURRENT_BINARY_DIR}/bubblewrap-debs
                     --root ${CMAKE_SOURCE_DIR} --rt-grade ${CMAKE_BINARY_DIR}/rt-grade
                     --mistakes-bin $<TARGET_FILE:rt-mistakes> --work ${CMAKE_CURRENT_BINARY_DIR}/graded/bwrap-${tag} --jobs 4)
    set_tests_properties("${name}" PROPERTIES LABELS grader TIMEOUT 900 PROCESSORS 2 SKIP_RETURN_CODE 77)
  endforeach()
  set(name "grader.core: a batch's folder names cannot break or spoof grades.csv and the reports, and a link is never graded")
  add_test(NAME "${name}"
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_batch_entries.py
                   --rt-grade ${CMAKE_BINARY_DIR}/rt-grade --root ${CMAKE_SOURCE_DIR} --work ${CMAKE_CURRENT_BINARY_DIR}/batch-entries)
  set_tests_properties("${name}" PROPERTIES LABELS grader TIMEOUT 600 PROCESSORS 2)
  set(name "grader.core: a sandbox that fails is the grader's fault: exit 2 and no score in every report and batch")
  add_test(NAME "${name}"
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_faults.py
                   --rt-grade ${CMAKE_BINARY_DIR}/rt-grade --root ${CMAKE_SOURCE_DIR} --work ${CMAKE_CURRENT_BINARY_DIR}/faults)
  set_tests_properties("${name}" PROPERTIES LABELS grader TIMEOUT 900 PROCESSORS 2 SKIP_RETURN_CODE 77)
endif()

# A grading's memory stays under the limit it is given (--memory 768, Gradescope's machine): the
# fixture whose renders fork four children of 1.5 GiB each, graded alone (it watches the machine's
# available memory) as root and under the fallback.
if(EXISTS ${CMAKE_SOURCE_DIR}/grader/CMakeLists.txt AND RT_HAVE_SOLUTION)
  foreach(variant root fallback)
    set(name "grader.memory: with --memory 768, a submission whose renders fork four 1.5 GiB children stays under it (${variant})")
    add_test(NAME "${name}"
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/grade_trees.py fixtures --only forks_memory
                     --variant ${variant} --root ${CMAKE_SOURCE_DIR} --rt-grade ${CMAKE_BINARY_DIR}/rt-grade
                     --mistakes-bin $<TARGET_FILE:rt-mistakes> --work ${CMAKE_CURRENT_BINARY_DIR}/graded/memory-${variant} --jobs 1)
    set_tests_properties("${name}" PROPERTIES LABELS grader TIMEOUT 600 RUN_SERIAL ON)
  endforeach()
endif()

# ./rt render with a tree that crashes or hangs says the signal or the time limit, the routine, the
# object, the scene and the pixel (framework/apps/render_watch.cpp).
if(RT_HAVE_SOLUTION)
  set(name "framework.render: a tree that crashes or hangs is reported with its routine, scene and pixel, and writes no image")
  add_test(NAME "${name}"
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_render_failures.py --root ${CMAKE_SOURCE_DIR}
                   --build ${CMAKE_BINARY_DIR} --mistakes-bin $<TARGET_FILE:rt-mistakes> --work ${CMAKE_CURRENT_BINARY_DIR}/render-failures)
  set_tests_properties("${name}" PROPERTIES LABELS framework.render TIMEOUT 300)
endif()

# Gradescope's Ubuntu 22.04 compiles with g++ 11: where it is installed, the autograder zip's
# end-to-end test builds the unzipped kit with it (the grader, the framework in both precisions,
# the SDK, then every tree it grades).
find_program(RT_GXX11 g++-11)
find_program(RT_GCC11 gcc-11)
set(gradescope_compiler)
if(RT_GXX11 AND RT_GCC11)
  set(gradescope_compiler --cc ${RT_GCC11} --cxx ${RT_GXX11})
endif()

# The zips: the handout holds no solution code and its README's commands work as a student types
# them; the autograder zip is complete and its run_autograder grades a submission in a stand-in
# /autograder.
if(RT_HAVE_SOLUTION)
  # Unzipped into a fresh folder: ./rt setup, ./rt test, ./rt render, ./rt preview (its window on
  # the suite's X display, hence the lock) and ./rt preview --headless --screenshot, as written;
  # then the test cases rt-grade writes for a buggy tree, each saved in tests/public/ and run there.
  set(name "grader.package: the handout unzips, holds no solution code, and its README's commands work as written")
  set(handout_grade)
  if(EXISTS ${CMAKE_SOURCE_DIR}/grader/CMakeLists.txt)
    set(handout_grade --rt-grade $<TARGET_FILE:rt-grade>)
    set(name "${name}, and the grader's test cases run there")
  endif()
  add_test(NAME "${name}"
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_packages.py handout
                   --root ${CMAKE_SOURCE_DIR} --work ${CMAKE_CURRENT_BINARY_DIR}/packages
                   --make-starter $<TARGET_FILE:rt-make-starter> ${handout_grade})
  set_tests_properties("${name}" PROPERTIES LABELS grader TIMEOUT 900 PROCESSORS 2 RESOURCE_LOCK x_display)
  if(EXISTS ${CMAKE_SOURCE_DIR}/grader/CMakeLists.txt)
    add_test(NAME "grader.package: the autograder zip holds setup.sh, run_autograder and the kit, not the project's tests"
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_packages.py gradescope
                     --root ${CMAKE_SOURCE_DIR} --work ${CMAKE_CURRENT_BINARY_DIR}/packages-zip)
    set_tests_properties("grader.package: the autograder zip holds setup.sh, run_autograder and the kit, not the project's tests"
                         PROPERTIES LABELS grader TIMEOUT 120)
    # setup.sh builds the unzipped kit (several minutes the first time; kept while the zip is the
    # same), with g++ 11 where it is here, then run_autograder grades as Gradescope runs it, as
    # root. 77: not root.
    set(name "grader.package: the autograder zip sets up in a stand-in /autograder and run_autograder grades as Gradescope runs it")
    add_test(NAME "${name}"
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_packages.py gradescope --end-to-end
                     ${gradescope_compiler} --root ${CMAKE_SOURCE_DIR} --work ${CMAKE_CURRENT_BINARY_DIR}/packages)
    set_tests_properties("${name}" PROPERTIES LABELS "grader;slow" TIMEOUT 3000 PROCESSORS 2 SKIP_RETURN_CODE 77)
  endif()
endif()
