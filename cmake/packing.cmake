# -scene packing (issue 6): tests of the packing scene and the performance benchmark.
# The DEM sphere packings the project carries (data/packings/README.md).
set(PFS_PACKINGS_DIR "${CMAKE_SOURCE_DIR}/data/packings")

add_executable(pfsinter_packing_tests
  ${CMAKE_SOURCE_DIR}/tests/unit/petsc_main.cpp
  ${CMAKE_SOURCE_DIR}/tests/packing/test_scene_packing.cpp)
target_link_libraries(pfsinter_packing_tests PRIVATE pfsinter_lib GTest::gtest)
target_compile_definitions(pfsinter_packing_tests PRIVATE PFS_PACKINGS_DIR="${PFS_PACKINGS_DIR}" PFS_TEST_TMP="${CMAKE_BINARY_DIR}")
target_compile_options(pfsinter_packing_tests PRIVATE -Wall -Wextra -Wno-missing-field-initializers)

enable_testing()
pfs_add_mpi_test(packing_unit_1rank 1 $<TARGET_FILE:pfsinter_packing_tests>)
pfs_add_mpi_test(packing_unit_2ranks 2 $<TARGET_FILE:pfsinter_packing_tests>)

add_test(NAME packing_cli
         COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tests/packing/test_packing_cli.py
                 $<TARGET_FILE:pfsinter> ${CMAKE_BINARY_DIR}/packing_cli ${PFS_PACKINGS_DIR}
                 ${CMAKE_SOURCE_DIR}/tests/contacts/data/malformed.cloud)
set_tests_properties(packing_cli PROPERTIES ENVIRONMENT
  "PYTHONPATH=${CMAKE_SOURCE_DIR}/python;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1;MPIEXEC=${MPIEXEC_EXECUTABLE}")

# Benchmarks (bench/run_all): STREAM triad, RHS throughput, K dependence, contact update, memory.
add_executable(pfsinter-bench ${CMAKE_SOURCE_DIR}/bench/pfsinter_bench.cpp)
target_link_libraries(pfsinter-bench PRIVATE pfsinter_lib)
target_compile_options(pfsinter-bench PRIVATE -Wall -Wextra -Wno-missing-field-initializers)
set_target_properties(pfsinter-bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# The options file of the README runs from the repository root (its relative packing path)
# and builds the scene its comments describe.
add_test(NAME packing_options_file
         COMMAND bash -c "set -o pipefail; \"$<TARGET_FILE:pfsinter>\" -options_file options/packing_51_mdi.opts -ts_max_steps 1 | grep -F 'grid 110 x 107 x 110, N_max 6 (6 grains near a cell), 51 grains'"
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
