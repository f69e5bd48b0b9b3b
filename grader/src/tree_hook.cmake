# Included by cmake/tree (RT_TREE_HOOKS) when the grader builds a tree: the grader's worker,
# linked with the tree. The worker's code is prebuilt in the framework build (rt::grade_worker_*);
# only this one-line entry compiles here, beside the tree's two files.
foreach(tree ${RT_TREE_NAME} ${RT_TREE_NAME}_double)
  if(TARGET rt_tree_${tree})
    get_target_property(precision rt_tree_${tree} RT_PRECISION)
    add_executable(rt-grade-worker-${tree} ${CMAKE_CURRENT_LIST_DIR}/worker_entry.cpp)
    target_link_libraries(rt-grade-worker-${tree} PRIVATE rt::grade_worker_${precision} rt_tree_${tree})
  endif()
endforeach()
