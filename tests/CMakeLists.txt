# Verification programs: each case is its own CTest test, so ctest -j2 runs
# them side by side and a failure names the case.
function(lamella_test_program name)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} lamella_core)
  target_compile_definitions(${name} PRIVATE LAMELLA_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  deal_ii_setup_target(${name})
  lamella_add_cases(${name} ${ARGN})
endfunction()

# Results (CSV) go to build/results; debug programs keep theirs apart so
# cases running side by side never share a file.
function(lamella_add_cases name)
  set(dir ${CMAKE_BINARY_DIR}/results)
  if(name MATCHES "\\.debug$")
    set(dir ${CMAKE_BINARY_DIR}/results/debug)
  endif()
  foreach(case ${ARGN})
    add_test(NAME ${name}.${case} COMMAND ${name} ${case})
    set_tests_properties(${name}.${case} PROPERTIES
      ENVIRONMENT "LAMELLA_RESULTS_DIR=${dir}")
  endforeach()
endfunction()

lamella_test_program(test_fem identities volumes mean_curvature generators readers
  foam_operators foam_volumes foam_validation)

# The FE core's unit tests once more with deal.II's assertions on and
# under AddressSanitizer and UBSan (LAMELLA_DEBUG_SANITIZE).
if(LAMELLA_DEBUG_TESTS)
  add_executable(test_fem.debug test_fem.cc)
  target_link_libraries(test_fem.debug lamella_core_debug)
  target_compile_definitions(test_fem.debug PRIVATE LAMELLA_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  deal_ii_setup_target(test_fem.debug DEBUG)
  lamella_debug_sanitize(test_fem.debug)
  set(debug_cases identities generators readers foam_operators foam_validation)
  lamella_add_cases(test_fem.debug ${debug_cases})
  list(TRANSFORM debug_cases PREPEND test_fem.debug.)
endif()
lamella_test_program(test_waves square_space square_fixed_wires sphere_space temporal_order stability energy_and_mass)

add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:lamella> ${CMAKE_SOURCE_DIR})
# lamella --study: table, CSV, order, chart, bad input.
add_test(NAME study COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/study_test.sh $<TARGET_FILE:lamella> ${CMAKE_SOURCE_DIR})

# The interference-colour module is plain C++ (no deal.II).
add_executable(test_interference_colour interference_colour_test.cc)
target_link_libraries(test_interference_colour lamella_core)
deal_ii_setup_target(test_interference_colour)
add_test(NAME interference_colour COMMAND test_interference_colour)

# Reliability (doc/reliability.md): bit-identical restart, refused damaged
# checkpoints, interruption by signals, SIGKILL at random instants.
lamella_test_program(test_restart flow_coupled flow_trapezoidal flow_tr_bdf2 flow_upwind flow_split flow_bfecc_sphere waves_crank_nicolson
  waves_symplectic transport motion_bubble motion_catenoid mesh_from_checkpoint damaged old_checkpoint remesh_double_bubble
  remesh_four_bubbles_t1 remesh_when_needed)
add_test(NAME interruption COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/interruption_test.sh $<TARGET_FILE:lamella> ${CMAKE_SOURCE_DIR})
add_test(NAME kill_resume COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/kill_resume_test.sh $<TARGET_FILE:lamella> ${CMAKE_SOURCE_DIR})
# A checkpoint resumes only its own run: copied ones refused, moved folders continue.
add_test(NAME resume_identity COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/resume_identity_test.sh $<TARGET_FILE:lamella> ${CMAKE_SOURCE_DIR})
add_test(NAME readme_examples COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/readme_examples_test.sh $<TARGET_FILE:lamella> ${CMAKE_SOURCE_DIR})
# Movie, diagnostics plot and PLY export read back by ffprobe and Python.
add_test(NAME media COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/media_test.sh $<TARGET_FILE:lamella> ${CMAKE_SOURCE_DIR})
add_test(NAME full_disk COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/full_disk_test.sh $<TARGET_FILE:lamella> ${CMAKE_SOURCE_DIR})
# A misspelt case name must fail, not pass with nothing run.
add_test(NAME runner_rejects_unknown_case
  COMMAND sh -c "\"$1\" bogus_case > /dev/null; [ $? -ne 0 ]" sh $<TARGET_FILE:test_waves>)
lamella_test_program(test_flow draining_equilibrium draining_transient mass stability subsonic evaporation
  strong_drag thin_film solver_tolerance split_wave_velocity rest_state spurious_velocity pressure_form_mass
  second_order_time tr_bdf2_constant positivity)

add_executable(test_render render_test.cc)
target_link_libraries(test_render lamella_core)
deal_ii_setup_target(test_render)
add_test(NAME render COMMAND test_render)
set_tests_properties(render PROPERTIES ENVIRONMENT "LAMELLA_RESULTS_DIR=${CMAKE_BINARY_DIR}/results")
lamella_test_program(test_advection translation trajectory rotation_scalar rotation_vector bfecc_symmetry robustness)

lamella_test_program(test_foam junction_constant junction_split junction_blob foam_mass three_films_equilibrium
  fill_from_junction continuity foam_waves foam_solvers)
lamella_test_program(test_output thickness_rate hdf5_velocity)
lamella_test_program(test_motion catenoid oscillation stability_limit volume_and_mass stability_map double_bubble border_normal_space
  volume_correction_weights weight relaxation_slide collapse_diagnosis mass_round_off auto_solver double_bubble_merge remeshed_equilibria four_bubbles_border_collapse ten_bubbles_clearance ten_bubbles_when_needed ten_bubbles_relax twenty_bubbles_steps)
lamella_test_program(test_remesh transfer_sampling liquid_through_edits velocity_transfer t1_pairing pocket_closure wedge_retraction ten_bubbles_plateau thickness_adaptivity)
# The authors' mesh lives beside the checkout (../shared/meshes); where it is
# missing the case says so and CTest counts it as skipped, not passed.
set_tests_properties(test_remesh.ten_bubbles_plateau test_motion.ten_bubbles_clearance test_motion.ten_bubbles_when_needed
  test_restart.remesh_when_needed PROPERTIES SKIP_RETURN_CODE 77)

# Every program (the application, the benchmarks, the test runners, the fuzz
# replays) prints usage for --help and refuses an unknown or incomplete
# argument with one line, without running anything or writing doc/data.
# (test_fem.debug is test_fem's source again, and 4 s per start under ASan.)
set(LAMELLA_PROGRAMS lamella lamella-benchmark lamella-flow-benchmark lamella-foam-benchmark
  lamella-motion-benchmark lamella-remesh-benchmark lamella-render-benchmark lamella-long-run test_fem test_waves test_flow test_advection test_foam
  test_output test_motion test_remesh test_remesh_checks test_restart test_interference_colour test_render
  fuzz_replay_obj fuzz_replay_gmsh fuzz_replay_parameters fuzz_replay_face_labels fuzz_replay_hdr)
list(TRANSFORM LAMELLA_PROGRAMS REPLACE "(.+)" "$<TARGET_FILE:\\1>")
add_test(NAME program_arguments
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/program_arguments_test.sh ${CMAKE_SOURCE_DIR} ${LAMELLA_PROGRAMS})

# A fresh build directory has no timing history: CTest is told which tests
# are long (seconds, measured with ctest -j2) so that it starts them first
# and no long test is left running alone at the end.
foreach(entry test_motion.catenoid:78 test_motion.oscillation:77 cli:74 kill_resume:47 program_arguments:34 study:38 media:24
              test_motion.double_bubble:37 test_motion.volume_and_mass:34 test_foam.continuity:31
              resume_identity:20 test_flow.rest_state:19 interruption:18 test_motion.stability_map:17 full_disk:16
              test_flow.stability:16 test_foam.three_films_equilibrium:15 test_foam.foam_mass:15 test_flow.mass:20
              test_motion.four_bubbles_border_collapse:45 test_motion.ten_bubbles_relax:26 test_motion.ten_bubbles_clearance:12 test_motion.twenty_bubbles_steps:20)
  string(REPLACE ":" ";" pair ${entry})
  list(GET pair 0 test)
  list(GET pair 1 seconds)
  set_tests_properties(${test} PROPERTIES COST ${seconds})
endforeach()

# The checks the remeshing runs on its result (self-intersections).
lamella_test_program(test_remesh_checks intersect_sphere intersect_two_spheres intersect_fold intersect_foam clearance_exact plateau_angles_exact)

# (The debug twin and the replays built on it run under the sanitizers.)
lamella_sanitizer_environment(${debug_cases} program_arguments)
