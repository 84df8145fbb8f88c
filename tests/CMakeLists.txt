# Unit tests: one file per module. MPI tests are registered per rank count
# (name_npN) with PROCESSORS set, so `ctest -j` does not oversubscribe; the
# Open MPI variables for running as root and --oversubscribe are set here, so
# nobody has to remember them.
set(SPLITSPH_MPIEXEC_ENV OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1)

function(splitsph_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;RANKS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest)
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
splitsph_test(test_snapshot SOURCES test_snapshot.cpp LIBS sph_io RANKS 1 2 3)
splitsph_test(test_physics SOURCES test_physics.cpp mpi_main.cpp LIBS sph_app RANKS 1 2)
