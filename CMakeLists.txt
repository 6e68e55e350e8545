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
deal_ii_setup_target(lamella_core)

# The FE core (base, mesh, fem) once more against deal.II's debug build
# (assertions on), for its unit tests. Only those sources: deal.II compiles
# slowly and the rest is exercised by the Release tests.
option(LAMELLA_DEBUG_TESTS "Also build the FE unit tests against deal.II's debug library" ON)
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

add_executable(lamella source/app/main.cc)
target_link_libraries(lamella lamella_core)
deal_ii_setup_target(lamella)

# Benchmarks: separate programs, not tests.
foreach(bench wave_benchmark:lamella-benchmark flow_benchmark:lamella-flow-benchmark
              foam_benchmark:lamella-foam-benchmark motion_benchmark:lamella-motion-benchmark)
  string(REPLACE ":" ";" pair ${bench})
  list(GET pair 0 source)
  list(GET pair 1 target)
  add_executable(${target} benchmarks/${source}.cc)
  target_link_libraries(${target} lamella_core)
  deal_ii_setup_target(${target})
endforeach()

enable_testing()
add_subdirectory(tests)

# --- Reliability switches (doc/reliability.md) -------------------------------
# Applied to every project target at the end, so they hold for targets added
# anywhere above.
option(LAMELLA_WERROR "Treat compiler warnings in the project's own files as errors (tools/run test, CI)" OFF)
# Files with known warnings that are being fixed: they still only warn.
# Remove a file from the list once it compiles cleanly.
set(LAMELLA_WERROR_EXEMPT source/mesh/generators.cc source/mesh/bubble_cluster.cc tests/test_fem.cc)
option(LAMELLA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (tools/run sanitize)" OFF)
option(LAMELLA_FUZZ "Also build the libFuzzer harnesses; needs clang (tools/run fuzz)" OFF)

add_subdirectory(fuzz)

# The deal.II headers nearly every file of the libraries includes, parsed
# once per library instead of once per file (doc/reliability.md: build time).
option(LAMELLA_PRECOMPILED_HEADERS "Precompile the deal.II headers the libraries use most" ON)
if(LAMELLA_PRECOMPILED_HEADERS)
  set(LAMELLA_PCH_HEADERS
    <deal.II/base/function_parser.h> <deal.II/base/parameter_handler.h> <deal.II/base/tensor.h>
    <deal.II/dofs/dof_handler.h> <deal.II/fe/fe_simplex_p.h> <deal.II/fe/mapping_fe.h>
    <deal.II/grid/tria.h> <deal.II/lac/sparse_matrix.h> <deal.II/lac/vector.h>
    <deal.II/lac/sparse_direct.h> <deal.II/lac/trilinos_precondition.h>)
  foreach(library lamella_core lamella_core_debug)
    if(TARGET ${library})
      target_precompile_headers(${library} PRIVATE ${LAMELLA_PCH_HEADERS})
    endif()
  endforeach()
  # ccache caches files built with a precompiled header only when told to.
  if(CCACHE_PROGRAM)
    set_property(TARGET lamella_core PROPERTY CXX_COMPILER_LAUNCHER
      ${CMAKE_COMMAND} -E env CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime
      ${CCACHE_PROGRAM})
    if(TARGET lamella_core_debug)
      set_property(TARGET lamella_core_debug PROPERTY CXX_COMPILER_LAUNCHER
        ${CMAKE_COMMAND} -E env CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime
        ${CCACHE_PROGRAM})
    endif()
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

foreach(target ${LAMELLA_TARGETS})
  if(LAMELLA_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(LAMELLA_SANITIZE)
    # GCC documents false -Wmaybe-uninitialized under the sanitizers.
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                                             -fno-sanitize-recover=undefined -Wno-maybe-uninitialized)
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
