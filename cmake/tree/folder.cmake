# Prints the build folder a tree folder keeps in a kit build:
#   cmake -DRT_FRAMEWORK_BUILD=BUILD -DRT_TREE_DIR=ABSOLUTE_PATH -P cmake/tree/folder.cmake
# BUILD/trees/ and the first 12 hex digits of the md5 of the tree's absolute path: one folder per
# tree, configured once (cmake/tree) and rebuilt as the tree changes. ./rt render --tree and the
# preview's --tree both ask this script, so that they share the build.
cmake_minimum_required(VERSION 3.22)
if(NOT RT_FRAMEWORK_BUILD OR NOT RT_TREE_DIR)
  message(FATAL_ERROR "usage: cmake -DRT_FRAMEWORK_BUILD=BUILD -DRT_TREE_DIR=PATH -P folder.cmake")
endif()
string(MD5 digest "${RT_TREE_DIR}")
string(SUBSTRING "${digest}" 0 12 id)
execute_process(COMMAND ${CMAKE_COMMAND} -E echo "${RT_FRAMEWORK_BUILD}/trees/${id}")
