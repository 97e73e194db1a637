cmake_minimum_required(VERSION 3.18)
project(pfsinter LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# -O3 -march=native: vector units and FMA of the machine that builds (the kernel is arithmetic-
# bound). PFS_PORTABLE=ON builds for any x86-64 (or other) CPU of the architecture instead.
# Never -ffast-math: the non-finite checks of the step need IEEE arithmetic.
option(PFS_PORTABLE "build without -march=native (a binary for other machines)" OFF)
if(PFS_PORTABLE)
  set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
else()
  set(CMAKE_CXX_FLAGS_RELEASE "-O3 -march=native -DNDEBUG")
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(PETSC REQUIRED IMPORTED_TARGET PETSc)
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5-openmpi)
find_package(MPI REQUIRED COMPONENTS C CXX)
find_library(METIS_LIBRARY metis REQUIRED)
find_path(METIS_INCLUDE_DIR metis.h REQUIRED)

# The library holds everything but the program entry points, so tests link the same code.
# Options table and grid layout: shared by the solver and the contact-system code.
add_library(pfsinter_base src/options.cpp src/grid.cpp src/tool_main.cpp)
target_include_directories(pfsinter_base PUBLIC include)
target_link_libraries(pfsinter_base PUBLIC PkgConfig::PETSC MPI::MPI_CXX)
target_compile_options(pfsinter_base PRIVATE -Wall -Wextra)

add_library(pfsinter_lib
  src/params.cpp
  src/scene.cpp
  src/scene_packing.cpp
  src/stencil.cpp
  src/sweep.cpp
  src/interface_lanes.cpp
  src/third_phase.cpp
  src/grain_sweep.cpp
  src/ts_fused.cpp
  src/rhs.cpp
  src/advection.cpp
  src/velocity.cpp
  src/mdi_absorption.cpp
  src/relist.cpp
  src/projection.cpp
  src/stable_step.cpp
  src/diffusion_substeps.cpp
  src/diagnostics.cpp
  src/coordination.cpp
  src/output.cpp
  src/stepper.cpp
  src/record.cpp
  src/checkpoint.cpp
  src/imex.cpp
  src/grid_fit.cpp
  src/run.cpp
)
target_include_directories(pfsinter_lib PUBLIC include ${METIS_INCLUDE_DIR})
target_link_libraries(pfsinter_lib PUBLIC pfsinter_base pfsinter_contacts PkgConfig::PETSC PkgConfig::HDF5 MPI::MPI_CXX ${METIS_LIBRARY})
target_compile_options(pfsinter_lib PRIVATE -Wall -Wextra -Wno-missing-field-initializers)

add_executable(pfsinter src/main.cpp)
target_link_libraries(pfsinter PRIVATE pfsinter_lib)

find_package(GTest REQUIRED)
enable_testing()
# MPI runs in tests: root needs the allow-run-as-root variables, 2 ranks may oversubscribe.
set(PFS_MPIEXEC ${MPIEXEC_EXECUTABLE} --oversubscribe)
function(pfs_add_mpi_test name nprocs)
  add_test(NAME ${name} COMMAND ${PFS_MPIEXEC} -n ${nprocs} ${ARGN})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT
    "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")
endfunction()

# The contact system (grain table, contact Mat, LSQR / linear fit) and its study tool.
include(cmake/contacts.cmake OPTIONAL)
# User tooling (options reference generator, ...) and the 3D packing work.
include(cmake/tools.cmake OPTIONAL)
include(cmake/packing.cmake OPTIONAL)
# The packing generator pfsinter-pack and its tests.
include(cmake/pack.cmake OPTIONAL)

add_subdirectory(tests)
