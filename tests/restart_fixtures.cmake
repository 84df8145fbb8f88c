# Bit-for-bit restart across rank counts, with dynamic refinement active on
# both sides of the restart (the dam break splits about 30 particles in its
# first 1000 steps and about 140 more in the next 1000, with rebalances).
# include()d from tests/CMakeLists.txt, after SPLITSPH_MPIEXEC_ENV is set:
#
#   restart_reference            1 rank, 2000 steps, never stopped
#   restart_first_A_B            A ranks, steps 0 to 1000 (checkpoint_000000.h5 at the end)
#   restart_continue_A_B         B ranks, --restart that checkpoint, to step 2000 (checkpoint_000001.h5)
#   restart_identical_A_B        compare_snapshots.py: the two final checkpoints are equal, particle
#                                fields and root attributes (time, step, dt, the output schedule,
#                                refinement counters, particles_left, ...) except those that depend
#                                on the rank count or the wall clock (SPLITSPH_RESTART_IGNORED_ATTRS)
#
# for A_B in 1_1, 2_2, 2_3, 4_1 and 16_3. Ctest fixtures order them (ctest -j runs
# them in parallel, within PROCESSORS). The continuation names its checkpoint
# file rather than "latest", so that a second ctest run, which rewrites the
# same folders, cannot restart from a previous run's final checkpoint.
set(SPLITSPH_RESTART_DIR ${CMAKE_CURRENT_BINARY_DIR}/restart)
# Differ legitimately: how many ranks wrote, wall-clock seconds, and the
# decomposition's counters (the 1-rank reference never rebalances), and the
# checkpoint's own number (the reference writes one checkpoint, the others two),
# and the attributes' checksums, which cover these.
set(SPLITSPH_RESTART_IGNORED_ATTRS attribute_checksums ranks_written refine_seconds rebalance_seconds rebalances particles_moved_by_rebalance
    checkpoint_index last_rebalance_imbalance_before last_rebalance_imbalance_after last_rebalance_seconds
    last_rebalance_moved merge_seconds)

# restart_series(PREFIX CASE FIRST_STEPS TOTAL_STEPS PAIRS...): the tests
# PREFIX_reference, PREFIX_first_A_B, PREFIX_continue_A_B, PREFIX_identical_A_B
# of the case file CASE (with the arguments in SPLITSPH_SERIES_SET, if set), stopped at FIRST_STEPS and continued to TOTAL_STEPS
# (--set time.max_steps: the one thing varied).
function(restart_series prefix case first total)
  set(args run ${case} --quiet ${SPLITSPH_SERIES_SET})
  set(root ${SPLITSPH_RESTART_DIR}/${prefix})
  add_test(NAME ${prefix}_reference
           COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 1 --oversubscribe $<TARGET_FILE:splitsph>
                   ${args} --set time.max_steps=${total} --out ${root}/reference)
  set_tests_properties(${prefix}_reference PROPERTIES PROCESSORS 1 ENVIRONMENT "${SPLITSPH_MPIEXEC_ENV}"
                       FIXTURES_SETUP ${prefix}_reference LABELS "mpi;restart;system")
  foreach(pair ${ARGN})
    string(REPLACE "_" ";" np "${pair}")
    list(GET np 0 np_a)
    list(GET np 1 np_b)
    set(dir ${root}/np${pair})
    add_test(NAME ${prefix}_first_${pair}
             COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${np_a} --oversubscribe $<TARGET_FILE:splitsph>
                     ${args} --set time.max_steps=${first} --out ${dir})
    splitsph_mpi_run(procs env ${np_a})
    set_tests_properties(${prefix}_first_${pair} PROPERTIES PROCESSORS ${procs}
                         ENVIRONMENT "${env}" FIXTURES_SETUP ${prefix}_first_${pair}
                         LABELS "mpi;restart;system")
    add_test(NAME ${prefix}_continue_${pair}
             COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${np_b} --oversubscribe $<TARGET_FILE:splitsph>
                     ${args} --set time.max_steps=${total} --out ${dir}
                     --restart ${dir}/checkpoints/checkpoint_000000.h5)
    splitsph_mpi_run(procs env ${np_b})
    set_tests_properties(${prefix}_continue_${pair} PROPERTIES PROCESSORS ${procs}
                         ENVIRONMENT "${env}" FIXTURES_REQUIRED ${prefix}_first_${pair}
                         FIXTURES_SETUP ${prefix}_continue_${pair} LABELS "mpi;restart;system")
    add_test(NAME ${prefix}_identical_${pair}
             COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tools/compare_snapshots.py
                     ${root}/reference/checkpoints/checkpoint_000000.h5 ${dir}/checkpoints/checkpoint_000001.h5
                     --ignore-attrs ${SPLITSPH_RESTART_IGNORED_ATTRS})
    set_tests_properties(${prefix}_identical_${pair} PROPERTIES
                         FIXTURES_REQUIRED "${prefix}_reference;${prefix}_continue_${pair}" LABELS "restart;system")
  endforeach()
endfunction()

restart_series(restart ${SPLITSPH_TEST_CASES}/dambreak_dynamic_restart.yaml 1000 2000 1_1 2_2 2_3 4_1 16_3)
# quick: a restart across rank counts, and one from 16 ranks to 3.
splitsph_quick(restart_reference restart_first_2_3 restart_continue_2_3 restart_identical_2_3 restart_first_16_3
               restart_continue_16_3 restart_identical_16_3)

# With merging active on both sides of the restart (35 merges before step
# 1000, about 100 after it, the calm counters carried by the checkpoint).
restart_series(restart_merge ${SPLITSPH_TEST_CASES}/dambreak_merge_restart.yaml 1000 2000 2_3 4_1)

# In 3D: the 3D dam break with dynamic refinement (about 110 splits before
# step 400 and 240 after it, rebalances on both sides).
restart_series(restart3d ${SPLITSPH_TEST_CASES}/dambreak_3d_dynamic_restart.yaml 400 800 2_3 4_1)
