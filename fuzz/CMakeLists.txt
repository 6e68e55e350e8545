# Fuzz harnesses of the readers (doc/reliability.md). Each harness is built
# twice: as a replay program in every build, which CTest runs on the seed
# corpus and on the inputs that once crashed (regressions/), and, with
# LAMELLA_FUZZ=ON and clang, as a libFuzzer program (tools/run fuzz).
# The mesh readers' replays are built on the debug twin (deal.II's
# assertions on, and in a normal build AddressSanitizer and UBSan too); the
# parameter file's needs the whole library.
set(LAMELLA_FUZZ_HARNESSES obj gmsh parameters face_labels hdr)
set(LAMELLA_FUZZ_MESH_HARNESSES obj gmsh face_labels)

foreach(harness ${LAMELLA_FUZZ_HARNESSES})
  add_executable(fuzz_replay_${harness} fuzz_${harness}.cc replay_main.cc)
  set(debug_twin OFF)
  if(TARGET lamella_core_debug AND harness IN_LIST LAMELLA_FUZZ_MESH_HARNESSES)
    set(debug_twin ON)
  endif()
  if(debug_twin)
    target_link_libraries(fuzz_replay_${harness} lamella_core_debug)
    deal_ii_setup_target(fuzz_replay_${harness} DEBUG)
    lamella_debug_sanitize(fuzz_replay_${harness})
  else()
    target_link_libraries(fuzz_replay_${harness} lamella_core)
    deal_ii_setup_target(fuzz_replay_${harness})
  endif()
  add_test(NAME fuzz_regressions.${harness}
    COMMAND fuzz_replay_${harness} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${harness}
            ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${harness})
  if(debug_twin)
    list(APPEND sanitized fuzz_regressions.${harness})
  endif()
endforeach()
lamella_sanitizer_environment(${sanitized})

if(LAMELLA_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "LAMELLA_FUZZ needs clang (cmake -DCMAKE_CXX_COMPILER=clang++)")
  endif()
  foreach(harness ${LAMELLA_FUZZ_HARNESSES})
    add_executable(fuzz_${harness} fuzz_${harness}.cc)
    target_link_libraries(fuzz_${harness} lamella_core)
    deal_ii_setup_target(fuzz_${harness})
    target_compile_options(fuzz_${harness} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(fuzz_${harness} PRIVATE -fsanitize=fuzzer,address,undefined)
  endforeach()
endif()
