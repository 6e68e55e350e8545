cmake_minimum_required(VERSION 3.13.4)

find_package(deal.II 9.4 REQUIRED HINTS ${DEAL_II_DIR} $ENV{DEAL_II_DIR})
deal_ii_initialize_cached_variables()
project(lamella LANGUAGES CXX)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# The model library: every module registers itself at load time, so it is a
# shared library (a static one would drop registrations nobody references).
file(GLOB_RECURSE LAMELLA_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_SOURCE_DIR}/source/*.cc)
list(FILTER LAMELLA_SOURCES EXCLUDE REGEX "source/app/main\\.cc$")
# Images: Embree casts the rays, libpng writes them. Meshes: gmsh's C++ API
# (Debian's libgmsh-dev has no CMake package).
find_package(embree 3 REQUIRED)
find_package(PNG REQUIRED)
find_library(GMSH_LIBRARY gmsh REQUIRED)
find_path(GMSH_INCLUDE_DIR gmsh.h REQUIRED)

add_library(lamella_core SHARED ${LAMELLA_SOURCES})
target_include_directories(lamella_core PUBLIC ${CMAKE_SOURCE_DIR}/include)
target_include_directories(lamella_core SYSTEM PRIVATE ${GMSH_INCLUDE_DIR})
target_link_libraries(lamella_core embree PNG::PNG ${GMSH_LIBRARY})
# The remeshing's self-intersection check (source/remesh/intersections.cc)
# is the only file that includes CGAL: header-only, with GMP and MPFR for
# its exact arithmetic. CGAL's interval filters need the rounding mode
# respected (-frounding-math): for that file alone, which also compiles it
# outside its folder's unity translation unit.
find_path(CGAL_INCLUDE_DIR CGAL/version.h REQUIRED)
find_library(GMP_LIBRARY gmp REQUIRED)
find_library(MPFR_LIBRARY mpfr REQUIRED)
set_source_files_properties(${CMAKE_SOURCE_DIR}/source/remesh/intersections.cc PROPERTIES
  COMPILE_OPTIONS -frounding-math COMPILE_DEFINITIONS "CGAL_USE_GMP;CGAL_USE_MPFR")
target_include_directories(lamella_core SYSTEM PRIVATE ${CGAL_INCLUDE_DIR})
target_link_libraries(lamella_core ${MPFR_LIBRARY} ${GMP_LIBRARY})
deal_ii_setup_target(lamella_core)

# The FE core (base, mesh, fem) once more against deal.II's debug build
# (assertions on), for its unit tests and the mesh readers' fuzz
# regressions. Only those sources: deal.II compiles slowly and the rest is
# exercised by the Release tests. Unless a whole build is instrumented
# already (LAMELLA_SANITIZE, LAMELLA_FUZZ), this twin is also built with
# AddressSanitizer and UBSan: the sanitizer subset every tools/run test (and
# so CI) runs (doc/reliability.md, "Sanitizers").
option(LAMELLA_DEBUG_TESTS "Also build the FE core and the mesh readers against deal.II's debug library, with the sanitizers, for their tests" ON)
if(LAMELLA_DEBUG_TESTS)
  file(GLOB LAMELLA_CORE_SOURCES CONFIGURE_DEPENDS
    ${CMAKE_SOURCE_DIR}/source/base/*.cc ${CMAKE_SOURCE_DIR}/source/mesh/*.cc
    ${CMAKE_SOURCE_DIR}/source/fem/*.cc)
  add_library(lamella_core_debug SHARED ${LAMELLA_CORE_SOURCES})
  target_include_directories(lamella_core_debug PUBLIC ${CMAKE_SOURCE_DIR}/include)
  target_include_directories(lamella_core_debug SYSTEM PRIVATE ${GMSH_INCLUDE_DIR})
  target_link_libraries(lamella_core_debug ${GMSH_LIBRARY})
  deal_ii_setup_target(lamella_core_debug DEBUG)
endif()

# Unity build (doc/reliability.md, "A clean build"): the libraries' files
# are compiled a folder at a time, one translation unit per module folder,
# so the precompiled deal.II headers (~0.7 GB) are loaded 8 times instead of
# 41 and shared templates are instantiated once per folder. Files of one
# folder therefore share their anonymous namespaces: a helper name must be
# unique in its folder (the compiler says "redefinition" otherwise). Turn
# it off for quick rebuilds of a single file while developing.
option(LAMELLA_UNITY_BUILD "Compile the library one module folder per translation unit" ON)
if(LAMELLA_UNITY_BUILD)
  foreach(library lamella_core lamella_core_debug)
    if(TARGET ${library})
      set_target_properties(${library} PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
    endif()
  endforeach()
  foreach(file ${LAMELLA_SOURCES})
    get_filename_component(folder ${file} DIRECTORY)
    get_filename_component(folder ${folder} NAME)
    set_source_files_properties(${file} PROPERTIES UNITY_GROUP ${folder})
  endforeach()
endif()

add_executable(lamella source/app/main.cc)
target_link_libraries(lamella lamella_core)
deal_ii_setup_target(lamella)

# Benchmarks: separate programs, not tests.
foreach(bench wave_benchmark:lamella-benchmark flow_benchmark:lamella-flow-benchmark
              foam_benchmark:lamella-foam-benchmark motion_benchmark:lamella-motion-benchmark
              remesh_benchmark:lamella-remesh-benchmark render_benchmark:lamella-render-benchmark)
  string(REPLACE ":" ";" pair ${bench})
  list(GET pair 0 source)
  list(GET pair 1 target)
  add_executable(${target} benchmarks/${source}.cc)
  target_link_libraries(${target} lamella_core)
  deal_ii_setup_target(${target})
endforeach()

# --- Reliability switches (doc/reliability.md) -------------------------------
# Applied to every project target at the end, so they hold for targets added
# anywhere above.
option(LAMELLA_WERROR "Treat compiler warnings in the project's own files as errors (tools/run test, CI)" OFF)
# Files with known warnings that are being fixed: they still only warn.
# Remove a file from the list once it compiles cleanly (all do now). A
# library file listed here leaves its unity translation unit.
set(LAMELLA_WERROR_EXEMPT)
option(LAMELLA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (tools/run sanitize)" OFF)
option(LAMELLA_FUZZ "Also build the libFuzzer harnesses; needs clang (tools/run fuzz)" OFF)
set(LAMELLA_SANITIZER_FLAGS -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
if(LAMELLA_DEBUG_TESTS AND NOT LAMELLA_SANITIZE AND NOT LAMELLA_FUZZ)
  set(LAMELLA_DEBUG_SANITIZE ON)
else()
  set(LAMELLA_DEBUG_SANITIZE OFF)
endif()

# LeakSanitizer can name (and so suppress, tools/lsan.supp) only libraries
# still loaded at exit, and Open MPI unloads its components in
# MPI_Finalize: this LD_PRELOAD shim makes dlclose a no-op. It is never
# instrumented (it is loaded into the test scripts' shells too).
add_library(lamella_keep_loaded SHARED tools/keep_loaded.cc)
# The environment of a test run under the sanitizers (the shim comes before
# the ASan runtime, hence verify_asan_link_order=0).
set(LAMELLA_SANITIZER_ENVIRONMENT
  "LD_PRELOAD=$<TARGET_FILE:lamella_keep_loaded>"
  "ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:detect_stack_use_after_return=0:verify_asan_link_order=0"
  "LSAN_OPTIONS=suppressions=${CMAKE_SOURCE_DIR}/tools/lsan.supp:print_suppressions=0"
  "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")

# The debug twin and the programs built on it are built with the
# sanitizers when LAMELLA_DEBUG_SANITIZE is on.
function(lamella_debug_sanitize target)
  if(LAMELLA_DEBUG_SANITIZE)
    target_compile_options(${target} PRIVATE ${LAMELLA_SANITIZER_FLAGS} -Wno-maybe-uninitialized)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()
# Called at the end of a directory's tests: the tests of sanitized programs
# run with the sanitizers' environment. Those named (the debug twin's) with
# LAMELLA_DEBUG_SANITIZE; with LAMELLA_SANITIZE every test of the directory.
function(lamella_sanitizer_environment)
  set(tests ${ARGN})
  if(LAMELLA_SANITIZE)
    get_property(tests DIRECTORY PROPERTY TESTS)
  elseif(NOT LAMELLA_DEBUG_SANITIZE)
    return()
  endif()
  if(tests)
    set_property(TEST ${tests} APPEND PROPERTY ENVIRONMENT ${LAMELLA_SANITIZER_ENVIRONMENT})
  endif()
endfunction()
if(TARGET lamella_core_debug)
  lamella_debug_sanitize(lamella_core_debug)
endif()

enable_testing()
add_subdirectory(tests)
add_subdirectory(fuzz)

# The deal.II headers nearly every file of the library includes, parsed
# once for the library and the ~20 programs built on it instead of once per
# file (doc/reliability.md, "A clean build"). Not for the debug twin: its 3
# unity files parse the headers faster than its header would be made
# (measured 103 s CPU without, 87 + 39 s with).
option(LAMELLA_PRECOMPILED_HEADERS "Precompile the deal.II headers the library uses most" ON)
if(LAMELLA_PRECOMPILED_HEADERS)
  target_precompile_headers(lamella_core PRIVATE
    <deal.II/base/function_parser.h> <deal.II/base/parameter_handler.h> <deal.II/base/tensor.h>
    <deal.II/dofs/dof_handler.h> <deal.II/fe/fe_simplex_p.h> <deal.II/fe/mapping_fe.h>
    <deal.II/grid/tria.h> <deal.II/lac/sparse_matrix.h> <deal.II/lac/vector.h>
    <deal.II/lac/sparse_direct.h> <deal.II/lac/trilinos_precondition.h>)
  # ccache caches files built with a precompiled header only when told to.
  if(CCACHE_PROGRAM)
    set_property(TARGET lamella_core PROPERTY CXX_COMPILER_LAUNCHER
      ${CMAKE_COMMAND} -E env CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime
      ${CCACHE_PROGRAM})
  endif()
endif()

# The long-run benchmark (not a test): 10^5 steps, drift, energy, memory.
add_executable(lamella-long-run benchmarks/long_run.cc)
target_link_libraries(lamella-long-run lamella_core)
deal_ii_setup_target(lamella-long-run)

function(lamella_targets_in dir out)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(sub ${subdirs})
    lamella_targets_in(${sub} more)
    list(APPEND targets ${more})
  endforeach()
  set(${out} ${targets} PARENT_SCOPE)
endfunction()
lamella_targets_in(${CMAKE_SOURCE_DIR} LAMELLA_TARGETS)

# The programs built on the library (the application, tests, benchmarks)
# reuse its precompiled header; it was compiled with the library's flags,
# so they get those too (measured: -31 % CPU for tests/test_flow.cc). The
# libFuzzer harnesses have flags of their own and keep theirs.
if(LAMELLA_PRECOMPILED_HEADERS)
  foreach(target ${LAMELLA_TARGETS})
    get_target_property(type ${target} TYPE)
    get_target_property(libraries ${target} LINK_LIBRARIES)
    if(type STREQUAL "EXECUTABLE" AND NOT target MATCHES "^fuzz_" AND "lamella_core" IN_LIST libraries)
      target_precompile_headers(${target} REUSE_FROM lamella_core)
      target_compile_definitions(${target} PRIVATE lamella_core_EXPORTS)
      set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    endif()
  endforeach()
endif()

list(REMOVE_ITEM LAMELLA_TARGETS lamella_keep_loaded)
foreach(target ${LAMELLA_TARGETS})
  if(LAMELLA_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(LAMELLA_SANITIZE)
    # GCC documents false -Wmaybe-uninitialized under the sanitizers.
    target_compile_options(${target} PRIVATE ${LAMELLA_SANITIZER_FLAGS} -Wno-maybe-uninitialized)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    # deal.II's flags are GCC's; clang ignores those it does not know.
    target_compile_options(${target} PRIVATE -Wno-unknown-warning-option -Wno-ignored-optimization-argument)
  endif()
  # The libFuzzer programs (fuzz_HARNESS) have their own flags (fuzz/).
  if(LAMELLA_FUZZ AND (NOT target MATCHES "^fuzz_" OR target MATCHES "^fuzz_replay_"))
    # The library and programs the harnesses run through are instrumented
    # for coverage and checked by the sanitizers too.
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endforeach()
foreach(file ${LAMELLA_WERROR_EXEMPT})
  set_property(SOURCE ${CMAKE_SOURCE_DIR}/${file} DIRECTORY ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/tests
               APPEND PROPERTY COMPILE_OPTIONS -Wno-error)
endforeach()
