# A project of its own that uses the installed anisofit as any other project would:
#   cmake -S tests/consumer -B B -DCMAKE_PREFIX_PATH=PREFIX && cmake --build B && B/consumer s.csv
# (tests/consumer/run.cmake does that against a fresh install of the build, as a CTest test).
cmake_minimum_required(VERSION 3.25)
project(anisofit_consumer LANGUAGES CXX)

find_package(anisofit 0.1 CONFIG REQUIRED)

add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE anisofit::fit anisofit::io)

# Every installed header in one translation unit, through the umbrella target: a header that
# includes one that is not installed fails here.
get_target_property(anisofit_include_dirs anisofit::core INTERFACE_INCLUDE_DIRECTORIES)
list(GET anisofit_include_dirs 0 anisofit_include_dir)
file(GLOB_RECURSE anisofit_headers RELATIVE ${anisofit_include_dir} ${anisofit_include_dir}/*.h)
list(LENGTH anisofit_headers count)
message(STATUS "anisofit: ${count} installed headers in ${anisofit_include_dir}")
set(every_header "")
foreach(header ${anisofit_headers})
  string(APPEND every_header "#include \"${header}\"\n")
endforeach()
file(CONFIGURE OUTPUT every_header.cc CONTENT "${every_header}")
add_library(every_header OBJECT ${CMAKE_CURRENT_BINARY_DIR}/every_header.cc)
target_link_libraries(every_header PRIVATE anisofit::anisofit)
