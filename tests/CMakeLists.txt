# Verification programs: each case is its own CTest test, so ctest -j2 runs
# them side by side and a failure names the case.
function(lamella_test_program name)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} lamella_core)
  target_compile_definitions(${name} PRIVATE LAMELLA_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  deal_ii_setup_target(${name})
  foreach(case ${ARGN})
    add_test(NAME ${name}.${case} COMMAND ${name} ${case})
    set_tests_properties(${name}.${case} PROPERTIES
      ENVIRONMENT "LAMELLA_RESULTS_DIR=${CMAKE_BINARY_DIR}/results")
  endforeach()
endfunction()

lamella_test_program(test_fem identities volumes mean_curvature generators readers)
lamella_test_program(test_waves square_space square_fixed_wires sphere_space temporal_order stability energy_and_mass)
