cmake_minimum_required(VERSION 3.25)
project(splitsph VERSION 0.1.0 LANGUAGES C CXX)

# Release by default: this is a simulation code, a Debug build is 20x slower.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SPLITSPH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SPLITSPH_WERROR "Treat warnings as errors" OFF)
option(SPLITSPH_NATIVE "Tune for the build machine (-march=native); same as SPLITSPH_ARCH=native" OFF)
# The target CPU of a cluster build (-march=VALUE, e.g. native, skylake-avx512,
# znver3, sapphirerapids); empty: the compiler's portable default (x86-64).
set(SPLITSPH_ARCH "" CACHE STRING "-march= value for the build (empty: portable)")
if(SPLITSPH_NATIVE AND SPLITSPH_ARCH STREQUAL "")
  set(SPLITSPH_ARCH native)
endif()

find_package(MPI REQUIRED COMPONENTS C)
set(HDF5_PREFER_PARALLEL TRUE)
find_package(HDF5 REQUIRED COMPONENTS C)
if(NOT HDF5_IS_PARALLEL)
  message(FATAL_ERROR "splitsph needs a parallel HDF5 (Debian: libhdf5-openmpi-dev)")
endif()
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(GTest REQUIRED)
find_package(OpenMP COMPONENTS CXX)
find_path(METIS_INCLUDE_DIR metis.h REQUIRED)
find_library(METIS_LIBRARY metis REQUIRED)

# Common compile options for every target of the project.
add_library(splitsph_options INTERFACE)
target_compile_options(splitsph_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion $<$<BOOL:${SPLITSPH_WERROR}>:-Werror>
  $<$<CONFIG:Release>:-O3>)
if(NOT SPLITSPH_ARCH STREQUAL "")
  target_compile_options(splitsph_options INTERFACE -march=${SPLITSPH_ARCH})
endif()
# Bitwise reproducibility across rank and thread counts: no FMA contraction
# that could differ between code paths.
target_compile_options(splitsph_options INTERFACE -ffp-contract=off)
# sqrt without the errno branch (no code reads errno after maths; the
# results are bitwise the same).
target_compile_options(splitsph_options INTERFACE -fno-math-errno)
if(SPLITSPH_SANITIZE)
  target_compile_options(splitsph_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(splitsph_options INTERFACE -fsanitize=address,undefined)
endif()

# --- src/: physics and serial data structures, no MPI -----------------------
add_library(sph_core STATIC
  src/config.cpp
  src/config/schema.cpp
  src/config/case_schema.cpp
  src/case_params.cpp
  src/physics.cpp
  src/scene.cpp
  src/version.cpp
  src/refine/kernel_error.cpp
  src/refine/refine.cpp
  src/refine/merge.cpp
)
target_include_directories(sph_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sph_core PUBLIC splitsph_options Eigen3::Eigen yaml-cpp)
if(OpenMP_CXX_FOUND)
  target_link_libraries(sph_core PUBLIC OpenMP::OpenMP_CXX)
endif()
target_compile_definitions(sph_core PUBLIC SPLITSPH_VERSION="${PROJECT_VERSION}")

# --- mpi/: decomposition, halo, migration, reductions ------------------------
add_library(sph_mpi STATIC
  mpi/comm.cpp
  mpi/decomposition.cpp
  mpi/dry_run.cpp
  mpi/partition.cpp
  mpi/sfc.cpp
  mpi/plan.cpp
)
target_include_directories(sph_mpi PUBLIC ${METIS_INCLUDE_DIR})
target_link_libraries(sph_mpi PUBLIC sph_core MPI::MPI_C ${METIS_LIBRARY})
# C API only: no Open MPI C++ bindings.
target_compile_definitions(sph_mpi PUBLIC OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)

# --- io/: parallel HDF5, XDMF, CSV, run summary ------------------------------
add_library(sph_io STATIC
  io/hdf5_file.cpp
  io/snapshot.cpp
  io/csv.cpp
  io/checkpoint.cpp
  io/checksum.cpp
)
target_include_directories(sph_io PUBLIC ${HDF5_INCLUDE_DIRS})
target_link_libraries(sph_io PUBLIC sph_mpi ${HDF5_C_LIBRARIES})
target_compile_definitions(sph_io PUBLIC ${HDF5_DEFINITIONS})

# --- app/: the run driver (one step, in order) and the executable ------------
add_library(sph_app STATIC app/runner.cpp app/run_state.cpp app/outputs.cpp app/measurements.cpp
  app/environment.cpp app/kernel_error_cmd.cpp app/keys_cmd.cpp app/plan_cmd.cpp app/restart.cpp)
target_link_libraries(sph_app PUBLIC sph_io CLI11::CLI11)
# `splitsph kernel-error` finds tools/plot_kernel_error.py here (or in
# $SPLITSPH_TOOLS_DIR); the physics libraries know no source path.
target_compile_definitions(sph_app PRIVATE SPLITSPH_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
add_executable(splitsph app/main.cpp)
target_link_libraries(splitsph PRIVATE sph_app)

enable_testing()
add_subdirectory(tests)
add_subdirectory(bench)
