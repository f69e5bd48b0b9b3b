# Runs rt-bench --quick into OUT and checks that its CSV files are there, name every variant in
# both precisions and every scene of SCENES. Invoked by ctest:
#   cmake -DBENCH=... -DOUT=... -DSCENES=... -P check_bench.cmake
file(REMOVE_RECURSE ${OUT})
execute_process(COMMAND ${BENCH} --quick --out ${OUT} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "rt-bench --quick failed (${rc}):\n${out}\n${err}")
endif()
foreach(f summary.csv accuracy.csv stability.csv stability_summary.csv special.csv cracks.csv scenes.csv embree.csv
          bvh_sizes.csv)
  if(NOT EXISTS ${OUT}/${f})
    message(FATAL_ERROR "rt-bench --quick did not write ${OUT}/${f}")
  endif()
endforeach()
# Fails with `what` unless a line of the CSV file starts with `prefix` (a regular expression).
function(require_row csv prefix what)
  file(STRINGS ${csv} lines)
  foreach(line IN LISTS lines)
    if(line MATCHES "^${prefix}")
      return()
    endif()
  endforeach()
  message(FATAL_ERROR "${csv} has no row for ${what}")
endfunction()

foreach(row "sphere,slides-quadratic" "sphere,stable-quadratic" "triangle,slides-area-sum" "triangle,edge-functions"
            "triangle,moller-trumbore" "triangle,watertight")
  foreach(precision float double)
    require_row(${OUT}/summary.csv "${row},${precision}," "${row} in ${precision}")
  endforeach()
endforeach()
# The scenes table must cover every scene file of SCENES.
file(GLOB sceneFiles ${SCENES}/*.json)
if(NOT sceneFiles)
  message(FATAL_ERROR "no scene files in ${SCENES}")
endif()
foreach(file IN LISTS sceneFiles)
  get_filename_component(scene ${file} NAME_WE)
  require_row(${OUT}/scenes.csv "${scene}," "the scene ${file}")
endforeach()
message(STATUS "rt-bench --quick: every variant is in ${OUT}/summary.csv")
