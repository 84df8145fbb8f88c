# Tiers. Every test carries at most one tier label, and a CMake test preset
# (CMakePresets.json) runs each tier:
#   unit   GoogleTest executables, serial or under mpirun: splitsph_test()
#          labels them (not those labelled slow). ctest --preset unit, under a
#          minute on 2 cores.
#   quick  short MPI and whole-program runs: what a developer runs before every
#          commit; ctest --preset quick runs unit and quick, under 5 minutes on
#          2 cores. A test joins it by LABELS quick or splitsph_quick(TEST...),
#          and so does every test that sets up a fixture it needs (checked when
#          configuring).
#   (none) the rest, slow ones included: only ctest --preset full (everything;
#          what scripts/test.sh and CI run).
# Other labels filter across the tiers: mpi (under mpirun), system (the whole
# program), restart, reference (tests/reference: stored results), slow.
# Scenarios are case files (tests/cases/, the shipped ones in cases/); --set
# is left where a test is about --set or varies one thing on purpose.
#
# MPI tests are registered per rank count (name_npN) with PROCESSORS set, so
# `ctest -j` does not oversubscribe; the Open MPI variables for running as
# root and --oversubscribe are set here, so nobody has to remember them.
set(SPLITSPH_MPIEXEC_ENV OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1)
set(SPLITSPH_TEST_CASES ${CMAKE_CURRENT_SOURCE_DIR}/cases)

# splitsph_mpi_run(VAR_PROCS VAR_ENV NP): the PROCESSORS and ENVIRONMENT of an
# NP-rank run. Up to 4 ranks: NP processors. More ranks (the many-rank runs,
# 8 and 16 on 2 cores): 2 processors, so that ctest runs the test alone, and
# Open MPI's yield-when-idle, so that ranks waiting in a collective give up
# their core instead of spinning (a 16-rank run takes seconds, not minutes).
function(splitsph_mpi_run var_procs var_env np)
  if(np GREATER 4)
    set(${var_procs} 2 PARENT_SCOPE)
    set(${var_env} "${SPLITSPH_MPIEXEC_ENV};OMPI_MCA_mpi_yield_when_idle=1" PARENT_SCOPE)
  else()
    set(${var_procs} ${np} PARENT_SCOPE)
    set(${var_env} "${SPLITSPH_MPIEXEC_ENV}" PARENT_SCOPE)
  endif()
endfunction()

# splitsph_quick(TEST...): puts the tests in the quick tier.
function(splitsph_quick)
  set_property(TEST ${ARGN} APPEND PROPERTY LABELS quick)
endfunction()

# Run once every test of this folder is declared (cmake_language DEFER): each
# test has at most one tier label, no slow test is in a tier, and the tests
# that set up a tier's fixtures are in that tier or below (unit < quick), so
# that `ctest --preset quick` lists what it runs.
function(splitsph_check_tiers)
  get_property(tests DIRECTORY PROPERTY TESTS)
  foreach(t ${tests})
    get_test_property(${t} FIXTURES_SETUP fixtures)
    if(NOT fixtures)
      continue()
    endif()
    foreach(f ${fixtures})
      set_property(DIRECTORY APPEND PROPERTY SPLITSPH_SETUP_${f} ${t})
    endforeach()
  endforeach()
  foreach(t ${tests})
    get_test_property(${t} LABELS labels)
    set(tiers ${labels})
    list(FILTER tiers INCLUDE REGEX "^(unit|quick)$")
    list(LENGTH tiers n)
    if(n GREATER 1)
      message(FATAL_ERROR "test ${t}: more than one tier label (${tiers}); see the top of tests/CMakeLists.txt")
    endif()
    if(n EQUAL 1 AND "slow" IN_LIST labels)
      message(FATAL_ERROR "test ${t}: labelled slow and in the ${tiers} tier")
    endif()
    if(n EQUAL 0)
      continue()
    endif()
    get_test_property(${t} FIXTURES_REQUIRED needed)
    if(NOT needed)
      continue()
    endif()
    foreach(f ${needed})
      get_property(setups DIRECTORY PROPERTY SPLITSPH_SETUP_${f})
      foreach(s ${setups})
        get_test_property(${s} LABELS setup_labels)
        if(NOT "unit" IN_LIST setup_labels AND (tiers STREQUAL "unit" OR NOT "quick" IN_LIST setup_labels))
          message(FATAL_ERROR "test ${t} (${tiers}) needs fixture ${f}, set up by ${s}, which is not in its tier")
        endif()
      endforeach()
    endforeach()
  endforeach()
endfunction()
cmake_language(DEFER CALL splitsph_check_tiers)

function(splitsph_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;RANKS;LABELS" ${ARGN})
  if(NOT "slow" IN_LIST T_LABELS)
    list(APPEND T_LABELS unit)
  endif()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest)
  # Tests read cases/ and data/ from the source tree.
  target_compile_definitions(${name} PRIVATE SPLITSPH_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  if(NOT T_RANKS)
    target_link_libraries(${name} PRIVATE GTest::gtest_main)
    add_test(NAME ${name} COMMAND ${name})
    set_tests_properties(${name} PROPERTIES ENVIRONMENT "${SPLITSPH_MPIEXEC_ENV}" LABELS "${T_LABELS}")
  else()
    foreach(np ${T_RANKS})
      add_test(NAME ${name}_np${np}
               COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${np} --oversubscribe
                       ${MPIEXEC_PREFLAGS} $<TARGET_FILE:${name}> ${MPIEXEC_POSTFLAGS})
      set_tests_properties(${name}_np${np} PROPERTIES PROCESSORS ${np}
                           ENVIRONMENT "${SPLITSPH_MPIEXEC_ENV}" LABELS "mpi;${T_LABELS}")
    endforeach()
  endif()
endfunction()

splitsph_test(test_kernel SOURCES test_kernel.cpp LIBS sph_core)
splitsph_test(test_cell_list SOURCES test_cell_list.cpp LIBS sph_core)
splitsph_test(test_config SOURCES test_config.cpp LIBS sph_core)
splitsph_test(test_kernel_error SOURCES test_kernel_error.cpp LIBS sph_core)
splitsph_test(test_refine SOURCES test_refine.cpp LIBS sph_core)
splitsph_test(test_merge SOURCES test_merge.cpp LIBS sph_core)
splitsph_test(test_refine_3d SOURCES test_refine_3d.cpp LIBS sph_core)
splitsph_test(test_diffusion SOURCES test_diffusion.cpp LIBS sph_core)
splitsph_test(test_pair_loop SOURCES test_pair_loop.cpp LIBS sph_core)
splitsph_test(test_boundary SOURCES test_boundary.cpp LIBS sph_core)
splitsph_test(test_state_check SOURCES test_state_check.cpp LIBS sph_core)
splitsph_test(test_snapshot SOURCES test_snapshot.cpp LIBS sph_io RANKS 1 2 3)
splitsph_test(test_checkpoint SOURCES test_checkpoint.cpp mpi_main.cpp LIBS sph_io RANKS 1 2 3)
splitsph_test(test_run_state SOURCES test_run_state.cpp mpi_main.cpp LIBS sph_app RANKS 1 2)
splitsph_test(test_decomposition SOURCES test_decomposition.cpp mpi_main.cpp LIBS sph_mpi RANKS 1 2 3 4)
splitsph_test(test_sfc SOURCES test_sfc.cpp LIBS sph_mpi)
splitsph_test(test_plan SOURCES test_plan.cpp mpi_main.cpp LIBS sph_app RANKS 1 3 4)
include(${CMAKE_CURRENT_SOURCE_DIR}/restart_fixtures.cmake)
add_test(NAME kill_during_checkpoint COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/kill_during_checkpoint.sh $<TARGET_FILE:splitsph> ${CMAKE_SOURCE_DIR})
set_tests_properties(kill_during_checkpoint PROPERTIES PROCESSORS 2 ENVIRONMENT "${SPLITSPH_MPIEXEC_ENV}"
                     LABELS "system;quick")
add_test(NAME probes_restart COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/probes_restart.sh $<TARGET_FILE:splitsph> ${CMAKE_SOURCE_DIR})
set_tests_properties(probes_restart PROPERTIES PROCESSORS 2 ENVIRONMENT "${SPLITSPH_MPIEXEC_ENV}"
                     LABELS "restart;system;quick")
add_test(NAME checkpoint_formats COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint_formats.sh $<TARGET_FILE:splitsph> ${CMAKE_SOURCE_DIR})
set_tests_properties(checkpoint_formats PROPERTIES PROCESSORS 2 ENVIRONMENT "${SPLITSPH_MPIEXEC_ENV}" LABELS "restart;system;quick")
add_test(NAME checkpoint_damage COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint_damage.sh $<TARGET_FILE:splitsph> ${CMAKE_SOURCE_DIR})
set_tests_properties(checkpoint_damage PROPERTIES PROCESSORS 3 ENVIRONMENT "${SPLITSPH_MPIEXEC_ENV}" LABELS "restart;system;quick")
# No function body in src/, mpi/, io/, app/ longer than 120 lines (the
# allowlist, with its reasons, is in the script).
add_test(NAME function_lengths COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tools/function_lengths.py
         --root ${CMAKE_SOURCE_DIR})
set_tests_properties(function_lengths PROPERTIES LABELS unit)
add_test(NAME plan_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/plan_cli.sh $<TARGET_FILE:splitsph> ${CMAKE_SOURCE_DIR})
set_tests_properties(plan_cli PROPERTIES ENVIRONMENT "${SPLITSPH_MPIEXEC_ENV}" LABELS "system;quick")
add_test(NAME cli_errors COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_errors.sh $<TARGET_FILE:splitsph> ${CMAKE_SOURCE_DIR})
set_tests_properties(cli_errors PROPERTIES ENVIRONMENT "${SPLITSPH_MPIEXEC_ENV}" LABELS "system;quick")
# cases/reference.yaml, generated from the schema (test_config checks that it
# is), runs as a case.
add_test(NAME reference_case_runs COMMAND $<TARGET_FILE:splitsph> run ${CMAKE_SOURCE_DIR}/cases/reference.yaml
                                          --set time.max_steps=1 --quiet --out reference_case_runs)
set_tests_properties(reference_case_runs PROPERTIES ENVIRONMENT "${SPLITSPH_MPIEXEC_ENV}" LABELS "system;quick")
# No allocation per step: a malloc-counting shim around a one-rank run.
add_library(malloc_count SHARED malloc_count.c)
target_link_libraries(malloc_count PRIVATE ${CMAKE_DL_LIBS})
add_test(NAME alloc_per_step COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/alloc_per_step.sh $<TARGET_FILE:splitsph>
                                     ${CMAKE_SOURCE_DIR} $<TARGET_FILE:malloc_count>)
set_tests_properties(alloc_per_step PROPERTIES ENVIRONMENT "${SPLITSPH_MPIEXEC_ENV}" LABELS "system;quick")

# More threads than a rank's cores: one warning naming the binding to use.
add_test(NAME threads_binding COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/threads_binding.sh $<TARGET_FILE:splitsph>
                                      ${CMAKE_SOURCE_DIR})
set_tests_properties(threads_binding PROPERTIES PROCESSORS 2 ENVIRONMENT "${SPLITSPH_MPIEXEC_ENV}"
                     LABELS "system;quick")
splitsph_test(test_probes SOURCES test_probes.cpp LIBS sph_core)
splitsph_test(test_probes_tank SOURCES test_probes_tank.cpp mpi_main.cpp LIBS sph_app RANKS 1 2 LABELS slow)
splitsph_test(test_physics SOURCES test_physics.cpp mpi_main.cpp LIBS sph_app RANKS 1 2 LABELS slow)

# invariance_series(PREFIX CASE EXTRA_LABELS RUN...): for each RUN (npN: N
# ranks; threads2: one rank, 2 threads) the test PREFIX_run_RUN, a run of the
# case file CASE (with the arguments in SPLITSPH_SERIES_SET, if set) writing PREFIX/RUN (fixture PREFIX_RUN), and for each RUN
# but np1 the test PREFIX_identical_np1_RUN: its final snapshot equals np1's,
# bit for bit (tools/compare_snapshots.py). EXTRA_LABELS: "" or ";slow".
function(invariance_series prefix case extra_labels)
  set(args run ${case} --quiet ${SPLITSPH_SERIES_SET})
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/${prefix})
  foreach(run ${ARGN})
    if(run STREQUAL "threads2")
      add_test(NAME ${prefix}_run_${run} COMMAND $<TARGET_FILE:splitsph> ${args} --threads 2 --out ${dir}/${run})
      set(procs 2)
      set(env "${SPLITSPH_MPIEXEC_ENV}")
      set(labels "system${extra_labels}")
    else()
      string(REGEX REPLACE "^np" "" np "${run}")
      add_test(NAME ${prefix}_run_${run}
               COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${np} --oversubscribe $<TARGET_FILE:splitsph>
                       ${args} --out ${dir}/${run})
      splitsph_mpi_run(procs env ${np})
      set(labels "mpi;system${extra_labels}")
    endif()
    set_tests_properties(${prefix}_run_${run} PROPERTIES PROCESSORS ${procs} ENVIRONMENT "${env}"
                         FIXTURES_SETUP ${prefix}_${run} LABELS "${labels}")
  endforeach()
  foreach(run ${ARGN})
    if(NOT run STREQUAL "np1")
      add_test(NAME ${prefix}_identical_np1_${run}
               COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tools/compare_snapshots.py
                       ${dir}/np1/snapshots/snapshot_000001.h5 ${dir}/${run}/snapshots/snapshot_000001.h5)
      set_tests_properties(${prefix}_identical_np1_${run} PROPERTIES
                           FIXTURES_REQUIRED "${prefix}_np1;${prefix}_${run}" LABELS "system${extra_labels}")
    endif()
  endforeach()
endfunction()

# Same answer on any number of ranks and threads: the dam break with dynamic
# refinement (about 200 splits and 20-30 rebalances in 2500 steps) run on 1,
# 2, 3 and 4 ranks (and on 2 threads) must end in the same particle state, to
# the bit, after sorting by id (tools/compare_snapshots.py).
# Point probes ride along (they only read the state): probes/points.csv must
# be the same text on every rank count (each probe's terms summed in id
# order); the floor, column, front and mid probes straddle rank borders in
# 30-220 of the 501 rows on 3 ranks (measured).
set(SPLITSPH_RANKS_CASE ${SPLITSPH_TEST_CASES}/dambreak_dynamic_probes.yaml)
# Many ranks on 2 cores (8 and 16, oversubscribed, yield-when-idle): 900
# particles on 16 ranks is 56 a rank at the start, and METIS leaves some
# ranks without particles at some rebalances (the old map is kept then);
# measured 7 s for the 16-rank run.
invariance_series(ranks ${SPLITSPH_RANKS_CASE} "" np1 np2 np3 np4 np8 np16 threads2)
foreach(other np2 np3 np4 np8 np16 threads2)
  add_test(NAME ranks_identical_points_np1_${other}
           COMMAND ${CMAKE_COMMAND} -E compare_files ${CMAKE_CURRENT_BINARY_DIR}/ranks/np1/probes/points.csv
                   ${CMAKE_CURRENT_BINARY_DIR}/ranks/${other}/probes/points.csv)
  set_tests_properties(ranks_identical_points_np1_${other} PROPERTIES FIXTURES_REQUIRED "ranks_np1;ranks_${other}"
                       LABELS system)
endforeach()
# quick: 1 against 3 and 16 ranks and against 2 threads.
splitsph_quick(ranks_run_np1 ranks_run_np3 ranks_run_np16 ranks_run_threads2 ranks_identical_np1_np3
               ranks_identical_np1_np16 ranks_identical_np1_threads2 ranks_identical_points_np1_np3
               ranks_identical_points_np1_np16 ranks_identical_points_np1_threads2)

# The Hilbert partitioner (decomposition.partitioner: hilbert, mpi/sfc.hpp)
# gives the same answer: the same dynamic dam break on 1, 4 and 16 ranks
# (its rebalances move the cuts), and a restart from 16 ranks onto 3
# (restart_hilbert_*, tests/restart_fixtures.cmake).
set(SPLITSPH_SERIES_SET --set decomposition.partitioner=hilbert)
invariance_series(hilbert ${SPLITSPH_RANKS_CASE} "" np1 np4 np16)
restart_series(restart_hilbert ${SPLITSPH_TEST_CASES}/dambreak_dynamic_restart.yaml 1000 2000 16_3)
unset(SPLITSPH_SERIES_SET)
# quick: 1 against 4 ranks, and the restart 16 -> 3 (the 16-rank run in the full suite).
splitsph_quick(hilbert_run_np1 hilbert_run_np4 hilbert_identical_np1_np4 restart_hilbert_reference restart_hilbert_first_16_3 restart_hilbert_continue_16_3
               restart_hilbert_identical_16_3)

# The same in 3D: the 3D dam break at its coarse spacing (1350 particles)
# with dynamic refinement (8 daughters; about 350 splits and 9 rebalances in
# 800 steps), point probes and water-height probes riding along.
invariance_series(ranks3d ${SPLITSPH_TEST_CASES}/dambreak_3d_dynamic_probes.yaml "" np1 np2 np3 np4 np8 threads2)
foreach(other np2 np3 np4 np8 threads2)
  foreach(csv points water_height)
    add_test(NAME ranks3d_identical_${csv}_np1_${other}
             COMMAND ${CMAKE_COMMAND} -E compare_files ${CMAKE_CURRENT_BINARY_DIR}/ranks3d/np1/probes/${csv}.csv
                     ${CMAKE_CURRENT_BINARY_DIR}/ranks3d/${other}/probes/${csv}.csv)
    set_tests_properties(ranks3d_identical_${csv}_np1_${other} PROPERTIES
                         FIXTURES_REQUIRED "ranks3d_np1;ranks3d_${other}" LABELS system)
  endforeach()
endforeach()
# quick: 1 against 2 ranks.
splitsph_quick(ranks3d_run_np1 ranks3d_run_np2 ranks3d_identical_np1_np2 ranks3d_identical_points_np1_np2
               ranks3d_identical_water_height_np1_np2)
add_test(NAME tools_3d COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools_3d.sh ${CMAKE_SOURCE_DIR}
                               ${CMAKE_CURRENT_BINARY_DIR}/ranks3d/np1)
set_tests_properties(tools_3d PROPERTIES FIXTURES_REQUIRED ranks3d_np1 LABELS system)

# Coarsening in 3D: the coarse 3D dam break refined in a zone (random
# rotations) and merged outside it, groups of 8 (586 splits and 62
# merges in 800 steps, 1 across ranks on 2), 1 and 2 ranks bitwise; at least 20 merges.
invariance_series(merge3d ${SPLITSPH_TEST_CASES}/dambreak_3d_merge.yaml "" np1 np2)
add_test(NAME merge3d_counts COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/merge_checks.py 20
                                     ${CMAKE_CURRENT_BINARY_DIR}/merge3d/np1 ${CMAKE_CURRENT_BINARY_DIR}/merge3d/np2)
set_tests_properties(merge3d_counts PROPERTIES FIXTURES_REQUIRED "merge3d_np1;merge3d_np2" LABELS system)

# One error discipline (tests/failure_exits.sh): a fault on rank 1 ends every
# rank with its exit code (4 blow-up, 5 I/O) within 30 s; a signal to one rank
# or the STOP file stops with a checkpoint (exit 3) that --restart continues.
set(SPLITSPH_FAILURE_CASES "blowup:2" "io_snapshot:2" "io_snapshot:3" "io_checkpoint:2" "io_checkpoint:3"
    "sigterm:2" "sigusr1:2" "stopfile:2")
foreach(c ${SPLITSPH_FAILURE_CASES})
  string(REPLACE ":" ";" parts "${c}")
  list(GET parts 0 mode)
  list(GET parts 1 np)
  add_test(NAME failure_${mode}_np${np}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/failure_exits.sh $<TARGET_FILE:splitsph> ${CMAKE_SOURCE_DIR}
                   ${mode} ${np})
  set_tests_properties(failure_${mode}_np${np} PROPERTIES PROCESSORS ${np} ENVIRONMENT "${SPLITSPH_MPIEXEC_ENV}"
                       TIMEOUT 200 LABELS "mpi;system;quick")
endforeach()

# Open sides let particles go: removed, counted, their mass booked.
add_test(NAME open_outflow_np2 COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/open_outflow.py
                                       $<TARGET_FILE:splitsph> ${CMAKE_SOURCE_DIR} 2)
set_tests_properties(open_outflow_np2 PROPERTIES PROCESSORS 2 ENVIRONMENT "${SPLITSPH_MPIEXEC_ENV}"
                     LABELS "mpi;system;quick")

# Balanced without refinement: the default periodic imbalance check keeps the
# dam break's 95th-percentile imbalance <= 1.15 on 2 ranks (900 particles; and
# 14,400 to t = 2.5 s, about 3.5 minutes: slow).
add_test(NAME imbalance_900_np2 COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/imbalance_p95.py
                                        $<TARGET_FILE:splitsph> ${CMAKE_SOURCE_DIR}/cases/dambreak.yaml 2 1.15)
set_tests_properties(imbalance_900_np2 PROPERTIES PROCESSORS 2 ENVIRONMENT "${SPLITSPH_MPIEXEC_ENV}"
                     LABELS "mpi;system;quick")
add_test(NAME imbalance_14400_np2 COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/imbalance_p95.py
                                          $<TARGET_FILE:splitsph> ${SPLITSPH_TEST_CASES}/dambreak_14400.yaml 2 1.15)
set_tests_properties(imbalance_14400_np2 PROPERTIES PROCESSORS 2 ENVIRONMENT "${SPLITSPH_MPIEXEC_ENV}"
                     TIMEOUT 1800 LABELS "mpi;system;slow")

# 64-bit counts: SPLITSPH_MAX_MESSAGE_BYTES=200 splits every halo, migration
# and rebalance message (and the all-gathers and broadcasts) into pieces:
# the MPI-layer tests pass unchanged, and the dynamic dam break on 3 ranks
# ends bitwise identical to the 1-rank run.
foreach(np 2 3)
  add_test(NAME test_decomposition_chunked_np${np}
           COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${np} --oversubscribe
                   $<TARGET_FILE:test_decomposition>)
  set_tests_properties(test_decomposition_chunked_np${np} PROPERTIES PROCESSORS ${np}
                       ENVIRONMENT "${SPLITSPH_MPIEXEC_ENV};SPLITSPH_MAX_MESSAGE_BYTES=200" LABELS "mpi;unit")
endforeach()
add_test(NAME ranks_run_np3_chunked
         COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 3 --oversubscribe $<TARGET_FILE:splitsph>
                 run ${SPLITSPH_RANKS_CASE} --quiet --out ${CMAKE_CURRENT_BINARY_DIR}/ranks/np3_chunked)
set_tests_properties(ranks_run_np3_chunked PROPERTIES PROCESSORS 3
                     ENVIRONMENT "${SPLITSPH_MPIEXEC_ENV};SPLITSPH_MAX_MESSAGE_BYTES=200"
                     FIXTURES_SETUP ranks_np3_chunked LABELS "mpi;system")
add_test(NAME ranks_identical_np1_np3_chunked
         COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tools/compare_snapshots.py
                 ${CMAKE_CURRENT_BINARY_DIR}/ranks/np1/snapshots/snapshot_000001.h5
                 ${CMAKE_CURRENT_BINARY_DIR}/ranks/np3_chunked/snapshots/snapshot_000001.h5)
set_tests_properties(ranks_identical_np1_np3_chunked PROPERTIES
                     FIXTURES_REQUIRED "ranks_np1;ranks_np3_chunked" LABELS system)

# The same with the Hilbert partitioner: its rebalance gathers the block
# costs on rank 0 point to point, in pieces.
add_test(NAME hilbert_run_np3_chunked
         COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 3 --oversubscribe $<TARGET_FILE:splitsph>
                 run ${SPLITSPH_RANKS_CASE} --quiet --set decomposition.partitioner=hilbert
                 --out ${CMAKE_CURRENT_BINARY_DIR}/hilbert/np3_chunked)
set_tests_properties(hilbert_run_np3_chunked PROPERTIES PROCESSORS 3
                     ENVIRONMENT "${SPLITSPH_MPIEXEC_ENV};SPLITSPH_MAX_MESSAGE_BYTES=200"
                     FIXTURES_SETUP hilbert_np3_chunked LABELS "mpi;system")
add_test(NAME hilbert_identical_np1_np3_chunked
         COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tools/compare_snapshots.py
                 ${CMAKE_CURRENT_BINARY_DIR}/hilbert/np1/snapshots/snapshot_000001.h5
                 ${CMAKE_CURRENT_BINARY_DIR}/hilbert/np3_chunked/snapshots/snapshot_000001.h5)
set_tests_properties(hilbert_identical_np1_np3_chunked PROPERTIES
                     FIXTURES_REQUIRED "hilbert_np1;hilbert_np3_chunked" LABELS system)

# Chained-restart soak: the dynamic dam break as a chain of jobs on 1, 2, 3,
# 2, 1 ranks (cycling), each stopped after 0.5 s by the STOP file or SIGTERM,
# at least 5 interruptions, final state equal to the uninterrupted run.
add_test(NAME local_chain_soak COMMAND bash ${CMAKE_SOURCE_DIR}/jobscripts/local_chain.sh 1 2 3 2 1)
set_tests_properties(local_chain_soak PROPERTIES PROCESSORS 3 TIMEOUT 900 LABELS "mpi;system;slow"
                     ENVIRONMENT "${SPLITSPH_MPIEXEC_ENV};SPLITSPH=$<TARGET_FILE:splitsph>;WORK=${CMAKE_CURRENT_BINARY_DIR}/local_chain;STOP_AFTER=0.5;STEPS=5000;MIN_STOPS=5")

# Density diffusion and particle shifting keep the answer rank- and thread-
# independent: Antuono's
# form (its renormalised gradient travels to the halo copies in a second
# exchange and is mirrored onto the wall ghosts) with dynamic refinement, so
# daughters and parents mix, on 1, 2, 3 ranks and on 2 threads, bitwise.
invariance_series(diffusion ${SPLITSPH_TEST_CASES}/dambreak_antuono_shifting.yaml "" np1 np2 np3 threads2)

# The kernel-gradient correction (its support pass reads owned, halo and
# ghost entries) with its surface form, the tangential, interface-weakened
# and density-correcting shift and the linear density of the daughters keep
# it too: the dynamic dam break with all of them.
invariance_series(correction ${SPLITSPH_TEST_CASES}/dambreak_correction.yaml "" np1 np3 threads2)

# Coarsening keeps the answer rank- and thread-independent: the dam break
# with the zone criterion over the right half of the column (540 splits at
# the first step) and merging outside it (min_steps 50): the daughters that
# flow out of the zone merge back, 193 groups in 2500 steps, some of them
# with siblings on two ranks (merges_across_ranks >= 1 is checked), on 1, 2,
# 3, 4 and 16 ranks (27 of the 195 merges across ranks on 16) and on 2
# threads, bitwise.
invariance_series(merge ${SPLITSPH_TEST_CASES}/dambreak_merge.yaml "" np1 np2 np3 np4 np16 threads2)
add_test(NAME merge_counts COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/merge_checks.py 150
                                   ${CMAKE_CURRENT_BINARY_DIR}/merge/np1 ${CMAKE_CURRENT_BINARY_DIR}/merge/np2
                                   ${CMAKE_CURRENT_BINARY_DIR}/merge/np3 ${CMAKE_CURRENT_BINARY_DIR}/merge/np4
                                   ${CMAKE_CURRENT_BINARY_DIR}/merge/np16)
set_tests_properties(merge_counts PROPERTIES FIXTURES_REQUIRED "merge_np1;merge_np2;merge_np3;merge_np4;merge_np16"
                     LABELS system)

# Three levels (slow, ~30 s a run): the drop splash with max_level 3 (4,700
# particles at the peak, levels 0-3 side by side) to t = 1.8 s, 890 merges;
# 1 and 2 ranks bitwise. The density bound is lowered as in the dam break
# (docs/method.md, "Coarsening": a level-3 spray particle reaches 0.5 rho0).
invariance_series(merge_level3 ${SPLITSPH_TEST_CASES}/drop_splash_level3.yaml ";slow" np1 np2)
add_test(NAME merge_level3_counts COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/merge_checks.py 500
                                          ${CMAKE_CURRENT_BINARY_DIR}/merge_level3/np1
                                          ${CMAKE_CURRENT_BINARY_DIR}/merge_level3/np2)
set_tests_properties(merge_level3_counts PROPERTIES FIXTURES_REQUIRED "merge_level3_np1;merge_level3_np2"
                     LABELS "system;slow")

# 3D physics: the tank at rest against the 2D criteria, the dam break
# against Martin & Moyce and against the 2D run (tests/*_3d.sh).
add_test(NAME tank_at_rest_3d COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tank_at_rest.sh $<TARGET_FILE:splitsph>
                                      ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/cases/tank_at_rest_3d.yaml 9000)
add_test(NAME dambreak_3d COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/dambreak_3d.sh $<TARGET_FILE:splitsph>
                                  ${CMAKE_SOURCE_DIR})
set_tests_properties(tank_at_rest_3d dambreak_3d PROPERTIES PROCESSORS 2 ENVIRONMENT "${SPLITSPH_MPIEXEC_ENV}"
                     LABELS "slow;system")

# The scaling tools in 3D at a tiny size (bench/scaling.sh weak and strong,
# bench_partition on a 3D snapshot): they run and write what they promise.
add_test(NAME scaling_smoke_3d COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scaling_smoke.sh ${CMAKE_SOURCE_DIR}
                                        ${CMAKE_BINARY_DIR})
set_tests_properties(scaling_smoke_3d PROPERTIES PROCESSORS 2 ENVIRONMENT "${SPLITSPH_MPIEXEC_ENV}" LABELS "mpi;system")

# Merging in water at rest: every group merges back, no flow (tests/merge_tank.sh).
add_test(NAME merge_tank COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/merge_tank.sh $<TARGET_FILE:splitsph>
                                 ${CMAKE_SOURCE_DIR})
set_tests_properties(merge_tank PROPERTIES LABELS "restart;system")

# Two levels of split and merge: the drop splash with max_level 2 (level-2
# daughters of level-1 daughters, merged back level by level), 1 and 3 ranks,
# bitwise; at least 100 merges.
invariance_series(merge_level2 ${SPLITSPH_TEST_CASES}/drop_splash_level2.yaml "" np1 np3)
add_test(NAME merge_level2_counts COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/merge_checks.py 100
                                          ${CMAKE_CURRENT_BINARY_DIR}/merge_level2/np1
                                          ${CMAKE_CURRENT_BINARY_DIR}/merge_level2/np3)
set_tests_properties(merge_level2_counts PROPERTIES FIXTURES_REQUIRED "merge_level2_np1;merge_level2_np3"
                     LABELS system)
# quick: merging, two levels, 1 against 3 ranks.
splitsph_quick(merge_level2_run_np1 merge_level2_run_np3 merge_level2_identical_np1_np3 merge_level2_counts)

# Stored references (tests/reference/README.md): five short runs against the
# diagnostics and probe series and the final state's statistics stored in
# the repository, with a tolerance per quantity (tools/reference.py check),
# so that a change of physics that is the same on every rank count fails
# too. Three read the 1-rank run of a series above (the same case file); the
# plain and the impact dam break have runs of their own.
function(reference_run name case)
  add_test(NAME reference_run_${name}
           COMMAND $<TARGET_FILE:splitsph> run ${case} --quiet --out ${CMAKE_CURRENT_BINARY_DIR}/reference/${name})
  set_tests_properties(reference_run_${name} PROPERTIES ENVIRONMENT "${SPLITSPH_MPIEXEC_ENV}"
                       FIXTURES_SETUP reference_${name} LABELS "system;reference;quick")
endfunction()
function(reference_check name run_dir fixture)
  add_test(NAME reference_${name} COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tools/reference.py check ${run_dir}
                                          ${CMAKE_CURRENT_SOURCE_DIR}/reference/${name})
  set_tests_properties(reference_${name} PROPERTIES FIXTURES_REQUIRED ${fixture} LABELS "system;reference;quick")
endfunction()
reference_run(dambreak ${CMAKE_SOURCE_DIR}/cases/dambreak.yaml)
reference_run(dambreak_impact ${SPLITSPH_TEST_CASES}/dambreak_impact_short.yaml)
reference_check(dambreak ${CMAKE_CURRENT_BINARY_DIR}/reference/dambreak reference_dambreak)
reference_check(dambreak_impact ${CMAKE_CURRENT_BINARY_DIR}/reference/dambreak_impact reference_dambreak_impact)
reference_check(dambreak_dynamic ${CMAKE_CURRENT_BINARY_DIR}/ranks/np1 ranks_np1)
reference_check(drop_splash_merge ${CMAKE_CURRENT_BINARY_DIR}/merge_level2/np1 merge_level2_np1)
reference_check(dambreak_3d ${CMAKE_CURRENT_BINARY_DIR}/ranks3d/np1 ranks3d_np1)
# The check can fail: the impact run changed in one quantity at a time (a
# diagnostics column, a probe column, the final velocities, a run.json
# counter) fails on that quantity; another case is refused.
add_test(NAME reference_detects COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/reference_detects.py
                                        ${CMAKE_CURRENT_BINARY_DIR}/reference/dambreak_impact
                                        ${CMAKE_CURRENT_SOURCE_DIR}/reference/dambreak_impact)
set_tests_properties(reference_detects PROPERTIES FIXTURES_REQUIRED reference_dambreak_impact
                     LABELS "system;reference;quick")

# The tank at rest with its middle third refined, for 146,711 steps (docs/validation/tank_at_rest_long.md
# "Hard cases"); at least 3000 particles at the end: the zone was split.
add_test(NAME tank_at_rest_long COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tank_at_rest.sh $<TARGET_FILE:splitsph>
                                        ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/cases/tank_at_rest_long.yaml 100000 3000)
set_tests_properties(tank_at_rest_long PROPERTIES PROCESSORS 2 ENVIRONMENT "${SPLITSPH_MPIEXEC_ENV}" LABELS "slow;system")

# tools/paper_report end to end (22 short runs of the paper's variants and
# the report, about 85 s on 2 cores): the speed-against-error report of docs/validation/paper_variants.md
# keeps running. The tool exits non-zero when a run, a figure or the report
# could not be made.
add_test(NAME paper_report COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tools/paper_report
                                   --out ${CMAKE_CURRENT_BINARY_DIR}/paper_report --force --jobs 2
                                   --binary $<TARGET_FILE:splitsph>)
set_tests_properties(paper_report PROPERTIES PROCESSORS 2 TIMEOUT 900 LABELS "system;slow")

# Documentation: every relative link and image in README.md, ARCHITECTURE.md,
# docs/**.md and data/**.md resolves (the file exists; an #anchor into a
# Markdown file names one of its headings, by GitHub's anchor rules).
add_test(NAME doc_links COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_doc_links.py ${CMAKE_SOURCE_DIR})
set_tests_properties(doc_links PROPERTIES LABELS quick)
