# Every dependency comes from Debian's packages; ./rt setup installs them.
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(glm CONFIG REQUIRED)
find_package(nlohmann_json 3 CONFIG REQUIRED)
find_package(tinyobjloader CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
# OpenImageIO's own CMake target lists /usr/include/opencv4 and fails where OpenCV's headers are
# absent: its pkg-config file says the same without that path.
pkg_check_modules(OpenImageIO REQUIRED IMPORTED_TARGET GLOBAL OpenImageIO)

# Warnings for the kit's own code (not exported: each target sets its own options).
function(rt_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
endfunction()
