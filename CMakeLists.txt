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
option(ANISOFIT_FUZZ "Build the libFuzzer targets of fuzz/ (clang; ASan + UBSan)" OFF)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(OpenEXR 3 REQUIRED CONFIG)
# imgcodecs only for the tests that decode the PNGs written (render/ writes them with libpng).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(PNG 1.6 REQUIRED)
find_package(CLI11 REQUIRED CONFIG)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(fmt REQUIRED)
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)
find_package(FastFloat REQUIRED CONFIG)  # header-only: core/parse.cc, not the installed headers

# The Python module (python/): AUTO builds it when pybind11, the Python headers and numpy are
# found. Never under sanitizers: an instrumented extension cannot load into a plain python3.
# The interpreter is Debian's (/usr/bin/python3, where scripts/install-deps.sh puts numpy and
# pytest) unless -DPython3_EXECUTABLE=... names another.
set(ANISOFIT_PYTHON AUTO CACHE STRING "Build the Python module: ON, OFF or AUTO (when found)")
set(ANISOFIT_PYTHON_ENABLED OFF)
if(ANISOFIT_SANITIZE AND ANISOFIT_PYTHON)
  message(STATUS "anisofit: no Python module under sanitizers (python3 cannot load it)")
elseif(ANISOFIT_PYTHON)
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  if(ANISOFIT_PYTHON STREQUAL "AUTO")
    find_package(Python3 COMPONENTS Interpreter Development.Module NumPy)
    find_package(pybind11 2.10 CONFIG QUIET)
  else()
    find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
    find_package(pybind11 2.10 CONFIG REQUIRED)
  endif()
  if(Python3_FOUND AND Python3_NumPy_FOUND AND pybind11_FOUND)
    set(ANISOFIT_PYTHON_ENABLED ON)
    # The module is a shared object linking the folders' static libraries.
    set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  else()
    message(STATUS "anisofit: no Python module (needs pybind11-dev, python3-dev, python3-numpy)")
  endif()
endif()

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
  # The layers' invariant checks (core/check.h) on in the sanitized pass, whatever NDEBUG.
  add_compile_definitions(ANISOFIT_CHECKS=1)
endif()

if(ANISOFIT_FUZZ)
  # Coverage for libFuzzer in every library; the fuzzer's main is linked into fuzz/ targets.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)

# A library of one folder's .cc files (header-only while the folder has none). Its headers
# are included by folder ("brdf/takagi.h") from the source root in the build tree, and from
# PREFIX/include/anisofit once installed; whatever links the library gets that directory.
# The warnings are the project's own: linked for the build tree only, so that an installed
# target does not carry them.
#
# PUBLIC_HEADERS names the folder's headers that are the installed C++ API
# (docs/architecture.md, "The installed library"); a library given them is installed and
# exported as anisofit::<folder> (an alias of that name in the build tree), the others stay
# inside the build tree.
function(anisofit_library name folder)
  cmake_parse_arguments(PARSE_ARGV 2 arg "" "" "PUBLIC_HEADERS")
  file(GLOB sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${folder}/*.cc)
  if(sources)
    add_library(${name} STATIC ${sources})
    target_link_libraries(${name} PRIVATE $<BUILD_INTERFACE:anisofit_warnings>)
    set(scope PUBLIC)
  else()
    add_library(${name} INTERFACE)
    set(scope INTERFACE)
  endif()
  target_include_directories(${name} ${scope} $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/anisofit>)
  if(arg_PUBLIC_HEADERS)
    list(TRANSFORM arg_PUBLIC_HEADERS PREPEND ${folder}/)
    target_sources(${name} ${scope} FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR}
                   FILES ${arg_PUBLIC_HEADERS})
    # The headers use C++20 (<span>, <numbers>, defaulted comparisons): so must their users.
    target_compile_features(${name} ${scope} cxx_std_20)
    set_target_properties(${name} PROPERTIES EXPORT_NAME ${folder})
    add_library(anisofit::${folder} ALIAS ${name})
    set_property(GLOBAL APPEND PROPERTY ANISOFIT_INSTALLED_LIBRARIES ${name})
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

# core/: the error type, number formatting and parsing, angles, the parallel-for. Standard
# library and {fmt}.
anisofit_library(anisofit_core core PUBLIC_HEADERS angles.h check.h error.h format.h interrupt.h
                 warning.h)
anisofit_link(anisofit_core fmt::fmt Threads::Threads)
target_link_libraries(anisofit_core PRIVATE $<BUILD_INTERFACE:FastFloat::fast_float>)

# brdf/: frames, chord, models T and O (their one branch-free body in lobe_kernel.h), parameter
# tables. Eigen only.
anisofit_library(anisofit_brdf brdf PUBLIC_HEADERS chord.h family.h frame.h ggx.h lobe_kernel.h
                 member_params.h model.h ohira.h params.h takagi.h units.h)
anisofit_link(anisofit_brdf anisofit_core Eigen3::Eigen)

# samples/: the Dataset, angular regions, synthetic designs and noise. No Ceres.
anisofit_library(anisofit_samples samples PUBLIC_HEADERS dataset.h reference_models.h regions.h
                 synthetic.h)
anisofit_link(anisofit_samples anisofit_brdf)

# fit/: residuals, the Ceres solver, covariance, model selection.
anisofit_library(anisofit_fit fit PUBLIC_HEADERS microfacet_fit.h options.h result.h selection.h
                 solver.h)
anisofit_link(anisofit_fit anisofit_samples Ceres::ceres Threads::Threads)
# The vector pass's square roots as vector instructions (no errno to set: their arguments are
# sums of squares). Its lanes are passed to and returned from the lobe kernels
# (brdf/lobe_kernel.h), which are always inlined: no call crosses the baseline/AVX2 boundary
# whose ABI -Wpsabi (GCC and clang) warns of.
set_source_files_properties(fit/vector_pass.cc PROPERTIES COMPILE_OPTIONS
                            "-fno-math-errno;-Wno-psabi")

# io/: sample files, JSON results, atomic writes, SHA-256 (OpenSSL). No Ceres.
anisofit_library(anisofit_io io PUBLIC_HEADERS alta.h astm.h csv.h fit_json.h formats.h merl.h mit.h
                 rgl.h rgl_warp.h utia.h)
anisofit_link(anisofit_io anisofit_samples nlohmann_json::nlohmann_json OpenEXR::OpenEXR
              OpenSSL::Crypto)

# render/: scenes, the ray caster, highlight measurement, EXR and PNG images. OpenCV's core
# and imgproc, not imgcodecs: that one library brings in some 110 more (GDAL, DICOM, video
# codecs) whose loading took about 0.1 s of every command's start; PNGs are libpng's.
anisofit_library(anisofit_render render)
anisofit_link(anisofit_render anisofit_io opencv_core opencv_imgproc PNG::PNG)
target_include_directories(anisofit_render SYSTEM INTERFACE ${OpenCV_INCLUDE_DIRS})

# export/: tabulation, BRDF Explorer shaders, renderer materials fitted to a model (and judged
# in render/'s scenes), and the renderers' scenes that show them (render/'s objects and camera).
anisofit_library(anisofit_export export)
anisofit_link(anisofit_export anisofit_fit anisofit_io anisofit_render)

# report/: SVG charts, the figures, renders and JSON of a comparison, the HTML page (its
# template report/page.html embedded at build time); the renderer's material of export/.
anisofit_library(anisofit_report report)
anisofit_link(anisofit_report anisofit_fit anisofit_render anisofit_export)
set(ANISOFIT_GENERATED ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_command(
  OUTPUT ${ANISOFIT_GENERATED}/report/page_template.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${ANISOFIT_GENERATED}/report
  COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/report/page.html
          -DOUT=${ANISOFIT_GENERATED}/report/page_template.h -DNAME=kPageTemplate
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/report/page.html
          ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_text.cmake
  COMMENT "Embedding report/page.html")
target_sources(anisofit_report PRIVATE ${ANISOFIT_GENERATED}/report/page_template.h)
target_include_directories(anisofit_report PRIVATE ${ANISOFIT_GENERATED})

# study/: the stability study (docs/stability.md): hard conditions x fitting methods over
# many seeds, each fit judged against its truth; the map's JSON, chart and doc.
anisofit_library(anisofit_study study)
anisofit_link(anisofit_study anisofit_fit anisofit_io anisofit_report)

# Everything below the command line, for the binaries that use it all.
set(ANISOFIT_ALL_LIBRARIES anisofit_report anisofit_export anisofit_study)

# The installed C++ library: the layers given PUBLIC_HEADERS above, as static libraries with
# those headers under PREFIX/include/anisofit/<folder>/, and a CMake package for
# find_package(anisofit CONFIG): targets anisofit::core, ::brdf, ::samples, ::fit, ::io and
# anisofit::anisofit, all of them (tests/consumer/ is a project that uses it).
get_property(ANISOFIT_INSTALLED_LIBRARIES GLOBAL PROPERTY ANISOFIT_INSTALLED_LIBRARIES)
# An installed header may include only installed ones: checked here, at every configure.
set(ANISOFIT_PUBLIC_HEADERS)
foreach(lib ${ANISOFIT_INSTALLED_LIBRARIES})
  get_target_property(headers ${lib} HEADER_SET)
  list(APPEND ANISOFIT_PUBLIC_HEADERS ${headers})
endforeach()
foreach(header ${ANISOFIT_PUBLIC_HEADERS})
  file(STRINGS ${header} includes REGEX "^#include \"")
  foreach(line ${includes})
    string(REGEX REPLACE "^#include \"([^\"]+)\".*" "\\1" included "${line}")
    if(NOT ${PROJECT_SOURCE_DIR}/${included} IN_LIST ANISOFIT_PUBLIC_HEADERS)
      file(RELATIVE_PATH name ${PROJECT_SOURCE_DIR} ${header})
      message(FATAL_ERROR "anisofit: the installed header ${name} includes \"${included}\", "
              "which is not installed: add it to its folder's PUBLIC_HEADERS, or keep it out "
              "of ${name}")
    endif()
  endforeach()
endforeach()
# anisofit::anisofit: the whole installed library.
add_library(anisofit_all INTERFACE)
target_link_libraries(anisofit_all INTERFACE anisofit_fit anisofit_io)
set_target_properties(anisofit_all PROPERTIES EXPORT_NAME anisofit)
add_library(anisofit::anisofit ALIAS anisofit_all)
set(ANISOFIT_EXPORTED_NAMES)
foreach(lib ${ANISOFIT_INSTALLED_LIBRARIES} anisofit_all)
  get_target_property(name ${lib} EXPORT_NAME)
  list(APPEND ANISOFIT_EXPORTED_NAMES ${name})
endforeach()
list(JOIN ANISOFIT_EXPORTED_NAMES " " ANISOFIT_EXPORTED_NAMES)  # the config's components
include(CMakePackageConfigHelpers)
set(ANISOFIT_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/anisofit)
install(TARGETS ${ANISOFIT_INSTALLED_LIBRARIES} anisofit_all EXPORT anisofitTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        FILE_SET HEADERS DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/anisofit)
install(EXPORT anisofitTargets NAMESPACE anisofit:: DESTINATION ${ANISOFIT_CMAKE_DIR})
configure_package_config_file(cmake/anisofitConfig.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/anisofitConfig.cmake
                              INSTALL_DESTINATION ${ANISOFIT_CMAKE_DIR})
# 0.x: a minor version may change the API.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/anisofitConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/anisofitConfig.cmake
        ${CMAKE_CURRENT_BINARY_DIR}/anisofitConfigVersion.cmake DESTINATION ${ANISOFIT_CMAKE_DIR})

# app/: the command line.
file(GLOB ANISOFIT_APP_SOURCES CONFIGURE_DEPENDS app/*.cc)
add_executable(anisofit ${ANISOFIT_APP_SOURCES})
target_link_libraries(anisofit PRIVATE ${ANISOFIT_ALL_LIBRARIES} CLI11::CLI11 anisofit_warnings)
target_compile_definitions(anisofit PRIVATE ANISOFIT_VERSION="${PROJECT_VERSION}")

# The bundled data `anisofit demo` uses, found relative to the binary: installed under
# PREFIX/share/anisofit beside PREFIX/bin, and copied to build/share/anisofit for the binary
# of the build tree (app/cmd_demo.cc).
set(ANISOFIT_BUNDLED_DATA data/synthetic/brushed_aluminium.csv
    data/synthetic/brushed_aluminium.json)
foreach(f ${ANISOFIT_BUNDLED_DATA})
  get_filename_component(f_name ${f} NAME)
  configure_file(${f} ${CMAKE_CURRENT_BINARY_DIR}/share/anisofit/${f_name} COPYONLY)
endforeach()
file(RELATIVE_PATH ANISOFIT_DATA_FROM_BIN ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_FULL_DATADIR}/anisofit)
target_compile_definitions(anisofit PRIVATE ANISOFIT_DATA_FROM_BIN="${ANISOFIT_DATA_FROM_BIN}")
install(TARGETS anisofit RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${ANISOFIT_BUNDLED_DATA} DESTINATION ${CMAKE_INSTALL_DATADIR}/anisofit)

# python/: the pybind11 module anisofit._anisofit and the package around it, laid out as
# build/python/anisofit/ (PYTHONPATH=build/python imports it) and installed beside the
# interpreter's other packages (ANISOFIT_PYTHON_INSTALL_DIR, relative to the install prefix).
if(ANISOFIT_PYTHON_ENABLED)
  file(GLOB ANISOFIT_PYTHON_SOURCES CONFIGURE_DEPENDS python/*.cc)
  pybind11_add_module(anisofit_python MODULE NO_EXTRAS ${ANISOFIT_PYTHON_SOURCES})
  target_link_libraries(anisofit_python PRIVATE anisofit_report anisofit_export anisofit_warnings)
  target_compile_definitions(anisofit_python PRIVATE ANISOFIT_VERSION="${PROJECT_VERSION}")
  set_target_properties(anisofit_python PROPERTIES OUTPUT_NAME _anisofit
                        LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/anisofit)
  file(GLOB ANISOFIT_PYTHON_FILES CONFIGURE_DEPENDS python/anisofit/*)
  foreach(file ${ANISOFIT_PYTHON_FILES})
    get_filename_component(name ${file} NAME)
    configure_file(${file} ${CMAKE_BINARY_DIR}/python/anisofit/${name} COPYONLY)
  endforeach()
  # Debian's python3 reads PREFIX/lib/python3.X/dist-packages, others site-packages.
  execute_process(
    COMMAND ${Python3_EXECUTABLE} -c
            "import sys; v = 'python%d.%d' % sys.version_info[:2]; d = 'dist' if any(p.endswith('/lib/' + v + '/dist-packages') for p in sys.path) else 'site'; print('lib/' + v + '/' + d + '-packages')"
    OUTPUT_VARIABLE ANISOFIT_PYTHON_PLATLIB OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(ANISOFIT_PYTHON_INSTALL_DIR "${ANISOFIT_PYTHON_PLATLIB}" CACHE PATH
      "Where cmake --install puts the anisofit package, relative to the prefix")
  install(TARGETS anisofit_python LIBRARY DESTINATION ${ANISOFIT_PYTHON_INSTALL_DIR}/anisofit)
  install(FILES ${ANISOFIT_PYTHON_FILES} DESTINATION ${ANISOFIT_PYTHON_INSTALL_DIR}/anisofit)
endif()

if(ANISOFIT_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  file(GLOB ANISOFIT_TEST_SOURCES CONFIGURE_DEPENDS tests/*_test.cc)
  # Each test binary links the layer it tests (by the prefix of its name) and nothing above
  # it, so a change in report/ does not rebuild the model tests.
  #
  # The suites that run the command line are named here: only they see ANISOFIT_BINARY (a
  # suite that uses it without being named does not compile) and they depend on the binary,
  # so `cmake --build --target SUITE` never runs them against a stale one. Labels: `cli` for
  # these, `unit` for the rest (`ctest -L unit -LE slow`: the library alone, in under a minute),
  # `python` for the pytest files, `study` for the reduced stability map (hundreds of fits),
  # and `slow` for it and the suites below: run by the plain pass, left out of the sanitized
  # one (scripts/test.sh).
  set(ANISOFIT_CLI_TESTS cli_blender_test cli_compare_batch_test cli_compare_progress_test cli_degenerate_test cli_eval_test
      cli_grammar_test
      cli_export_test cli_memory_test cli_report_swap_test cli_rgl_test cli_safety_test
      cli_compare_light_scale_test cli_light_scale_test cli_saturation_test fit_stability_test
      render_test
      report_test synthetic_test)
  set(ANISOFIT_STUDY_TESTS fit_stability_test)
  # Suites of whole comparisons whose property is not the memory behaviour of the code they
  # run (a batch's file handling, the progress lines, the report folder's swap under a
  # signal): labelled `slow` too, and run by the plain pass only. Under the sanitizer a case
  # took 1 to 4.5 minutes; the code they go through runs there in report_test,
  # cli_degenerate_test and io_swap_test (the swap at every step, in process).
  # cli_blender_test renders in Blender's Cycles (a few seconds of a second program).
  # cli_export_test runs `export` a few dozen times, each fitting the renderers' GGX with every
  # objective (25 to 105 s a case under the sanitizer); the same code runs there in
  # export_renderer_test, export_scene_test and export_blender_test.
  set(ANISOFIT_SLOW_CLI_TESTS cli_blender_test cli_compare_batch_test cli_compare_progress_test
      cli_report_swap_test cli_export_test)
  # The statistical suites of the fitter (coverage of intervals, selection rates, recovery over
  # grids of truths): hundreds of fits of the code the other fit_ suites run once each under
  # the sanitizer, where one case took over 8 minutes. `unit slow`: the plain pass only.
  # export_material_choice_test: a dozen GGX fits with their renders for the diffuse rule (90 s
  # under the sanitizer); fit_microfacet_test and export_renderer_test run that code there.
  set(ANISOFIT_SLOW_UNIT_TESTS fit_calibration_test fit_recovery_test fit_selection_test
      fit_false_alarm_test export_material_choice_test study_false_alarm_test)
  # Suites whose cases share one costly fixture (SetUpTestSuite): one CTest test for the whole
  # binary, so the fixture is made once, not once a case in a process of its own.
  # cli_blender_test: one Blender render for all its cases.
  set(ANISOFIT_WHOLE_BINARY_TESTS cli_blender_test report_test)
  set(ANISOFIT_TEST_LAYERS core brdf paper samples synthetic fit io render report export study)
  set(ANISOFIT_TEST_LIB_core anisofit_core)
  set(ANISOFIT_TEST_LIB_brdf anisofit_brdf Ceres::ceres)  # ceres::Jet as the gradient oracle
  set(ANISOFIT_TEST_LIB_paper anisofit_brdf)
  set(ANISOFIT_TEST_LIB_samples anisofit_samples)
  set(ANISOFIT_TEST_LIB_synthetic anisofit_io)
  set(ANISOFIT_TEST_LIB_fit anisofit_fit)
  set(ANISOFIT_TEST_LIB_io anisofit_io)
  set(ANISOFIT_TEST_LIB_render anisofit_render)
  set(ANISOFIT_TEST_LIB_report anisofit_report)
  set(ANISOFIT_TEST_LIB_export anisofit_export)
  set(ANISOFIT_TEST_LIB_study anisofit_study)  # its pieces in process (`unit`, no fits)
  # The scene tests read Mitsuba's XML with the parser Mitsuba itself uses.
  find_package(pugixml REQUIRED CONFIG)
  set(ANISOFIT_TEST_EXTRA_export_scene_test pugixml::pugixml)
  # The tests that read back the PNGs written decode them with an independent decoder.
  foreach(t cli_compare_batch_test render_test report_density_test report_test)
    set(ANISOFIT_TEST_EXTRA_${t} opencv_imgcodecs)
  endforeach()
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
                          anisofit_warnings ${ANISOFIT_TEST_EXTRA_${test_name}})
    target_compile_definitions(${test_name} PRIVATE
      ANISOFIT_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
    if(test_name IN_LIST ANISOFIT_STUDY_TESTS)
      set(test_labels study cli slow)
    elseif(test_name IN_LIST ANISOFIT_SLOW_CLI_TESTS)
      set(test_labels cli slow)
    elseif(test_name IN_LIST ANISOFIT_SLOW_UNIT_TESTS)
      set(test_labels unit slow)
    elseif(test_name IN_LIST ANISOFIT_CLI_TESTS)
      set(test_labels cli)
    else()
      set(test_labels unit)
    endif()
    if(test_name IN_LIST ANISOFIT_CLI_TESTS)
      target_compile_definitions(${test_name} PRIVATE ANISOFIT_BINARY="$<TARGET_FILE:anisofit>")
      add_dependencies(${test_name} anisofit)
    endif()
    if(test_name IN_LIST ANISOFIT_WHOLE_BINARY_TESTS)
      add_test(NAME ${test_name} COMMAND ${test_name})
      set_tests_properties(${test_name} PROPERTIES TIMEOUT 900 LABELS "${test_labels}")
    else()
      gtest_discover_tests(${test_name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
      # The labels are set by a file CTest reads after the discovered cases: given to
      # gtest_discover_tests, a list of labels loses all but its first.
      set(labels_file ${CMAKE_CURRENT_BINARY_DIR}/${test_name}_labels.cmake)
      file(WRITE ${labels_file}
           "foreach(t IN LISTS ${test_name}_TESTS)\n"
           "  set_tests_properties(\"\${t}\" PROPERTIES LABELS \"${test_labels}\")\n"
           "endforeach()\n")
      set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${labels_file})
    endif()
  endforeach()
  # tests/python/: one CTest test per pytest file, run against the module in the build tree.
  # test_pip_install (`python slow`) pip-installs the clone into a fresh venv, building the
  # module again in build-pip/ with this build's compiler and flags (ANISOFIT_PIP_CMAKE_ARGS),
  # so that ccache makes most of it hits.
  if(ANISOFIT_PYTHON_ENABLED)
    file(GLOB ANISOFIT_PYTHON_TESTS CONFIGURE_DEPENDS tests/python/test_*.py)
    set(ANISOFIT_SLOW_PYTHON_TESTS test_pip_install)
    set(ANISOFIT_PIP_CMAKE_ARGS "-DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE} -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER} -DANISOFIT_WERROR=${ANISOFIT_WERROR}")
    foreach(test_file ${ANISOFIT_PYTHON_TESTS})
      get_filename_component(test_name ${test_file} NAME_WE)
      add_test(NAME python_${test_name}
               COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test_file}
               WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
      set_tests_properties(python_${test_name} PROPERTIES TIMEOUT 300 LABELS python ENVIRONMENT
        "PYTHONPATH=${CMAKE_BINARY_DIR}/python;ANISOFIT_BINARY=$<TARGET_FILE:anisofit>;ANISOFIT_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1;ANISOFIT_PIP_CMAKE_ARGS=${ANISOFIT_PIP_CMAKE_ARGS}")
      if(test_name IN_LIST ANISOFIT_SLOW_PYTHON_TESTS)
        set_tests_properties(python_${test_name} PROPERTIES TIMEOUT 1800 LABELS "python;slow")
      endif()
    endforeach()
  endif()
  # tests/python/test_json_schemas.py validates every JSON output of the binary against
  # docs/schemas/, and test_doc_commands.py runs the command examples of README.md and docs/:
  # they need python3 (pytest, jsonschema) and the binary only, so they are registered
  # without the module too (the schema check of the module's to_json() is skipped then).
  # `cli slow` besides `python`: they run whole comparisons and batches, as the batch suite
  # does.
  set(ANISOFIT_CLI_PYTHON_TESTS test_json_schemas test_doc_commands)
  if(NOT ANISOFIT_PYTHON_ENABLED)
    if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
      set(Python3_EXECUTABLE /usr/bin/python3)
    endif()
    find_package(Python3 COMPONENTS Interpreter)
    if(Python3_Interpreter_FOUND)
      foreach(test_name ${ANISOFIT_CLI_PYTHON_TESTS})
        add_test(NAME python_${test_name}
                 COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                         ${CMAKE_CURRENT_SOURCE_DIR}/tests/python/${test_name}.py
                 WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
        set_tests_properties(python_${test_name} PROPERTIES ENVIRONMENT
          "ANISOFIT_BINARY=$<TARGET_FILE:anisofit>;ANISOFIT_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
      endforeach()
    endif()
  endif()
  foreach(test_name ${ANISOFIT_CLI_PYTHON_TESTS})
    if(TEST python_${test_name})
      set_tests_properties(python_${test_name} PROPERTIES TIMEOUT 900 LABELS "python;cli;slow")
    endif()
  endforeach()
  # tests/consumer/: the installed package used by a project of its own (find_package, link,
  # run), against an install of the whole build into build/consumer/prefix, so it needs a full
  # build first. `cli slow`: half a minute of configuring and compiling, run by the plain pass.
  # Not in a sanitized build, whose libraries link only into programs built with sanitizers.
  if(NOT ANISOFIT_SANITIZE AND NOT ANISOFIT_FUZZ)
    add_test(NAME consumer_test
             COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR}
                     -DWORK_DIR=${CMAKE_BINARY_DIR}/consumer -DCXX=${CMAKE_CXX_COMPILER}
                     "-DGENERATOR=${CMAKE_GENERATOR}" -DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/consumer/run.cmake)
    set_tests_properties(consumer_test PROPERTIES TIMEOUT 900 LABELS "cli;slow")
  endif()
endif()

if(ANISOFIT_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  file(GLOB ANISOFIT_BENCH_SOURCES CONFIGURE_DEPENDS bench/*.cc)
  foreach(bench_source ${ANISOFIT_BENCH_SOURCES})
    get_filename_component(bench_name ${bench_source} NAME_WE)
    add_executable(${bench_name} ${bench_source})
    if(bench_name STREQUAL "textbook_fit")
      # The program a Ceres user writes: Ceres, Eigen, nlohmann-json and the header-only
      # brdf/takagi.h, none of anisofit's libraries (whose shared dependencies it would load).
      target_include_directories(${bench_name} PRIVATE ${PROJECT_SOURCE_DIR})
      target_link_libraries(${bench_name} PRIVATE Ceres::ceres Eigen3::Eigen
                            nlohmann_json::nlohmann_json anisofit_warnings)
      continue()
    endif()
    target_link_libraries(${bench_name} PRIVATE ${ANISOFIT_ALL_LIBRARIES} benchmark::benchmark
                          anisofit_warnings)
    target_compile_definitions(${bench_name} PRIVATE
      ANISOFIT_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  endforeach()
endif()

if(ANISOFIT_FUZZ)
  # fuzz/NAME_fuzz.cc: one libFuzzer target NAME_fuzz per reader (docs/fuzzing.md); the
  # fit-file reader's lives in export/.
  file(GLOB ANISOFIT_FUZZ_SOURCES CONFIGURE_DEPENDS fuzz/*_fuzz.cc)
  foreach(fuzz_source ${ANISOFIT_FUZZ_SOURCES})
    get_filename_component(fuzz_name ${fuzz_source} NAME_WE)
    add_executable(${fuzz_name} ${fuzz_source})
    target_link_libraries(${fuzz_name} PRIVATE anisofit_io)
    if(fuzz_name STREQUAL "fitjson_fuzz")
      target_link_libraries(${fuzz_name} PRIVATE anisofit_export)  # the fit-file reader
    endif()
    target_link_options(${fuzz_name} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
