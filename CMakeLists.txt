# Vigil: predictive collision watchdog for an industrial robot cell.
cmake_minimum_required(VERSION 3.25)
project(vigil VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(VIGIL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VIGIL_BUILD_TESTS "Build the test suite" ON)
option(VIGIL_BUILD_BENCH "Build the benchmarks" ON)
# libFuzzer build (clang only, ./vigil fuzz; docs/fuzzing.md): every library is built with
# coverage, ASan and UBSan; only the fuzz targets of tests/fuzz are linked.
option(VIGIL_FUZZ "Build the libFuzzer targets (clang) instead of the tests" OFF)
if(VIGIL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "VIGIL_FUZZ needs clang (CXX=clang++-14); found ${CMAKE_CXX_COMPILER_ID}")
  endif()
  set(VIGIL_BUILD_TESTS OFF CACHE BOOL "" FORCE)
  set(VIGIL_BUILD_BENCH OFF CACHE BOOL "" FORCE)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(VIGIL_FUZZ=1)
  # Line tables are all a fuzzer's stack traces need; -O1 keeps ASan fast and builds quicker.
  set(CMAKE_C_FLAGS_RELWITHDEBINFO "-O1 -gline-tables-only -DNDEBUG")
  set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O1 -gline-tables-only -DNDEBUG")
endif()

if(VIGIL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(VIGIL_SANITIZE=1)
endif()

# Runtime dependencies (docs/dependencies.md says why each is here).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(ccd REQUIRED)
find_package(Qhull REQUIRED)
find_package(urdfdom REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CycloneDDS REQUIRED)
find_package(PNG REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)  # DDS Security: certificate checks (docs/security.md)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)  # sd_notify of the service (docs/install.md)
# Test and benchmark peers only: never linked into a product target.
if(VIGIL_BUILD_TESTS OR VIGIL_BUILD_BENCH)
  find_package(GTest REQUIRED)
  find_package(benchmark REQUIRED)
  find_package(fcl REQUIRED)
endif()

# Source folder: tests only (their data under tests/data). Product binaries find theirs in
# <executable>/../share/vigil (vigil/core/data_dir.hpp), in the build tree as when installed.
set(VIGIL_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
include(GNUInstallDirs)
# cmake --install and cpack take what is built (./vigil install / package build first): a
# package test in ctest must not start a build.
set(CMAKE_SKIP_INSTALL_ALL_DEPENDENCY TRUE)

# Warnings as errors on Vigil's own code only.
function(vigil_target_defaults target)
  if(VIGIL_FUZZ)  # clang warns differently from the g++ build that keeps -Werror
    target_compile_options(${target} PRIVATE -Wall -Wextra)
  else()
    target_compile_options(${target} PRIVATE -Wall -Wextra -Werror -Wno-error=deprecated-declarations)
  endif()
endfunction()

# Harness targets exist to test the product (emulator, scenario runner, allocation hook, link
# impairment, scale cells; docs/architecture.md, "Product and harness"). Product targets never
# link them: the test tree.product_never_links_harness reads the graph to prove it.
function(vigil_harness target)
  set_property(TARGET ${target} PROPERTY VIGIL_HARNESS TRUE)
  set_property(GLOBAL APPEND PROPERTY VIGIL_HARNESS_TARGETS ${target})
endfunction()

add_subdirectory(common)
add_subdirectory(firmware)
add_subdirectory(sim_controller)
add_subdirectory(hostlink)
# Install rules, systemd units, the Debian package (docs/install.md).
add_subdirectory(packaging)

if(VIGIL_BUILD_TESTS)
  enable_testing()
  include(GoogleTest)
  # vigil_add_test(NAME name LABEL unit|integration|scenario SOURCES ... LIBS ...)
  function(vigil_add_test)
    cmake_parse_arguments(T "" "NAME;LABEL;TIMEOUT" "SOURCES;LIBS" ${ARGN})
    if(NOT T_TIMEOUT)
      set(T_TIMEOUT 300)
    endif()
    add_executable(${T_NAME} ${T_SOURCES})
    vigil_target_defaults(${T_NAME})
    target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} vigil::test_support GTest::gtest GTest::gtest_main
                                            Threads::Threads)
    set_target_properties(${T_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
    # Scenario tests judge real-time safety end to end (two processes, DDS, a 16 ms loop):
    # they run alone, not beside other tests on a 2-core runner, so that what they measure is
    # Vigil and not the machine's load.
    set(_serial FALSE)
    if(T_LABEL STREQUAL "scenario")
      set(_serial TRUE)
    endif()
    gtest_discover_tests(${T_NAME}
      PROPERTIES LABELS ${T_LABEL} TIMEOUT ${T_TIMEOUT} RUN_SERIAL ${_serial}
                 ENVIRONMENT "VIGIL_BIN_DIR=${CMAKE_BINARY_DIR}/bin"
                 ENVIRONMENT_MODIFICATION "VIGIL_SOURCE_DIR=set:${VIGIL_SOURCE_DIR}"
      DISCOVERY_TIMEOUT 60)
  endfunction()
  add_subdirectory(tests)
endif()
if(VIGIL_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# The target graph as CMake states it, for tests/tree and docs/architecture.md: a line per
# target, "<name> <kind> <folder> -> <the Vigil targets it links directly>", kind being product,
# harness (vigil_harness) or test (defined under tests/).
function(vigil_collect_targets dir out)
  get_property(_targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  get_property(_subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(_sub ${_subdirs})
    vigil_collect_targets(${_sub} _more)
    list(APPEND _targets ${_more})
  endforeach()
  set(${out} ${_targets} PARENT_SCOPE)
endfunction()
function(vigil_write_target_graph file)
  vigil_collect_targets(${CMAKE_SOURCE_DIR} _all)
  set(_lines "")
  foreach(_t ${_all})
    get_target_property(_type ${_t} TYPE)
    if(_type STREQUAL "UTILITY")
      continue()
    endif()
    get_target_property(_dir ${_t} SOURCE_DIR)
    file(RELATIVE_PATH _folder ${CMAKE_SOURCE_DIR} ${_dir})
    get_target_property(_harness ${_t} VIGIL_HARNESS)
    if(_harness)
      set(_kind harness)
    elseif(_folder MATCHES "^tests(/|$)")
      set(_kind test)
    else()
      set(_kind product)
    endif()
    if(_type STREQUAL "INTERFACE_LIBRARY")
      get_target_property(_links ${_t} INTERFACE_LINK_LIBRARIES)
    else()
      get_target_property(_links ${_t} LINK_LIBRARIES)
    endif()
    set(_deps "")
    foreach(_l ${_links})
      if(_l MATCHES "^vigil::")  # every vigil:: name is an alias of a Vigil target
        get_target_property(_l ${_l} ALIASED_TARGET)
      endif()
      if(_l IN_LIST _all)
        list(APPEND _deps ${_l})
      endif()
    endforeach()
    list(REMOVE_DUPLICATES _deps)
    list(SORT _deps)
    string(REPLACE ";" " " _deps "${_deps}")
    list(APPEND _lines "${_t} ${_kind} ${_folder} -> ${_deps}")
  endforeach()
  list(SORT _lines)
  string(REPLACE ";" "\n" _text "${_lines}")
  file(WRITE ${file} "${_text}\n")
endfunction()
vigil_write_target_graph(${CMAKE_BINARY_DIR}/vigil-target-graph.txt)
