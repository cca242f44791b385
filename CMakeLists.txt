cmake_minimum_required(VERSION 3.25)
project(anisofit VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ANISOFIT_WERROR "Treat compiler warnings as errors" OFF)
option(ANISOFIT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ANISOFIT_BUILD_TESTS "Build the test suite" ON)
option(ANISOFIT_BUILD_BENCH "Build the benchmarks" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(OpenEXR 3 REQUIRED CONFIG)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(CLI11 REQUIRED CONFIG)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(fmt REQUIRED)

# Warnings apply to the project's own targets only (dependencies come in as system headers).
add_library(anisofit_warnings INTERFACE)
target_compile_options(anisofit_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor $<$<BOOL:${ANISOFIT_WERROR}>:-Werror>
                       # GCC 12 reports false -Wrestrict on std::string concatenation (GCC bug 105329).
                       $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
if(ANISOFIT_SANITIZE)
  # Sanitizer instrumentation makes GCC 12's -Wmaybe-uninitialized report false positives
  # inside the standard library (std::regex, std::function); the plain build keeps it.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined
                      $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
  add_link_options(-fsanitize=address,undefined)
endif()

# A library of one folder's .cc files (header-only while the folder has none).
function(anisofit_library name folder)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cc)
  if(sources)
    add_library(${name} STATIC ${sources})
    target_link_libraries(${name} PRIVATE anisofit_warnings)
  else()
    add_library(${name} INTERFACE)
  endif()
endfunction()
function(anisofit_link name)
  get_target_property(type ${name} TYPE)
  if(type STREQUAL "INTERFACE_LIBRARY")
    target_link_libraries(${name} INTERFACE ${ARGN})
  else()
    target_link_libraries(${name} PUBLIC ${ARGN})
  endif()
endfunction()

include_directories(${CMAKE_CURRENT_SOURCE_DIR})

# core/: the error type, number formatting and parsing, angles, the parallel-for. Standard
# library and {fmt}.
anisofit_library(anisofit_core core)
anisofit_link(anisofit_core fmt::fmt Threads::Threads)

# brdf/: frames, chord, models T and O, parameter tables. Eigen only.
anisofit_library(anisofit_brdf brdf)
anisofit_link(anisofit_brdf anisofit_core Eigen3::Eigen)

# samples/: the Dataset, angular regions, synthetic designs and noise. No Ceres.
anisofit_library(anisofit_samples samples)
anisofit_link(anisofit_samples anisofit_brdf)

# fit/: residuals, the Ceres solver, covariance, model selection.
anisofit_library(anisofit_fit fit)
anisofit_link(anisofit_fit anisofit_samples Ceres::ceres Threads::Threads)

# io/: sample files, JSON results, atomic writes. No Ceres.
anisofit_library(anisofit_io io)
anisofit_link(anisofit_io anisofit_samples nlohmann_json::nlohmann_json)

# render/: scenes, the ray caster, highlight measurement, EXR and PNG images.
anisofit_library(anisofit_render render)
anisofit_link(anisofit_render anisofit_io ${OpenCV_LIBS} OpenEXR::OpenEXR)
target_include_directories(anisofit_render SYSTEM INTERFACE ${OpenCV_INCLUDE_DIRS})

# report/: charts and the comparison report.
anisofit_library(anisofit_report report)
anisofit_link(anisofit_report anisofit_fit anisofit_render)

# Everything below the command line, for the binaries that use it all.
set(ANISOFIT_ALL_LIBRARIES anisofit_report)

# app/: the command line.
file(GLOB ANISOFIT_APP_SOURCES CONFIGURE_DEPENDS app/*.cc)
add_executable(anisofit ${ANISOFIT_APP_SOURCES})
target_link_libraries(anisofit PRIVATE ${ANISOFIT_ALL_LIBRARIES} CLI11::CLI11 anisofit_warnings)
target_compile_definitions(anisofit PRIVATE
  ANISOFIT_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  ANISOFIT_VERSION="${PROJECT_VERSION}")

if(ANISOFIT_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  file(GLOB ANISOFIT_TEST_SOURCES CONFIGURE_DEPENDS tests/*_test.cc)
  # Each test binary links the layer it tests (by the prefix of its name) and nothing above
  # it, so a change in report/ does not rebuild the model tests. A test that runs the command
  # line (it names ANISOFIT_BINARY) also waits for the binary to be built.
  set(ANISOFIT_TEST_LAYERS core brdf paper samples synthetic fit io render report)
  set(ANISOFIT_TEST_LIB_core anisofit_core)
  set(ANISOFIT_TEST_LIB_brdf anisofit_brdf Ceres::ceres)  # ceres::Jet as the gradient oracle
  set(ANISOFIT_TEST_LIB_paper anisofit_brdf)
  set(ANISOFIT_TEST_LIB_samples anisofit_samples)
  set(ANISOFIT_TEST_LIB_synthetic anisofit_io)
  set(ANISOFIT_TEST_LIB_fit anisofit_fit)
  set(ANISOFIT_TEST_LIB_io anisofit_io)
  set(ANISOFIT_TEST_LIB_render anisofit_render)
  set(ANISOFIT_TEST_LIB_report anisofit_report)
  foreach(test_source ${ANISOFIT_TEST_SOURCES})
    get_filename_component(test_name ${test_source} NAME_WE)
    string(REGEX REPLACE "_.*" "" test_layer ${test_name})
    if(test_layer IN_LIST ANISOFIT_TEST_LAYERS)
      set(test_libs ${ANISOFIT_TEST_LIB_${test_layer}})
    else()
      set(test_libs ${ANISOFIT_ALL_LIBRARIES})  # command-line and cross-layer tests
    endif()
    add_executable(${test_name} ${test_source})
    target_link_libraries(${test_name} PRIVATE ${test_libs} GTest::gtest_main GTest::gmock
                          anisofit_warnings)
    target_compile_definitions(${test_name} PRIVATE
      ANISOFIT_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
      ANISOFIT_BINARY="$<TARGET_FILE:anisofit>")
    file(READ ${test_source} test_text)
    if(test_text MATCHES "ANISOFIT_BINARY")
      add_dependencies(${test_name} anisofit)
    endif()
    gtest_discover_tests(${test_name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
  endforeach()
endif()

if(ANISOFIT_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  file(GLOB ANISOFIT_BENCH_SOURCES CONFIGURE_DEPENDS bench/*.cc)
  foreach(bench_source ${ANISOFIT_BENCH_SOURCES})
    get_filename_component(bench_name ${bench_source} NAME_WE)
    add_executable(${bench_name} ${bench_source})
    target_link_libraries(${bench_name} PRIVATE ${ANISOFIT_ALL_LIBRARIES} benchmark::benchmark
                          anisofit_warnings)
    target_compile_definitions(${bench_name} PRIVATE
      ANISOFIT_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  endforeach()
endif()
