# pfsinter-pack (issue 15): random dense sphere packings (green bodies) for -scene packing;
# the generator in a small library so that the unit tests call its pieces.
add_library(pfsinter_pack ${CMAKE_SOURCE_DIR}/src/pack_generator.cpp)
target_link_libraries(pfsinter_pack PUBLIC pfsinter_contacts)
# No FMA contraction: the same bits on every x86-64 (-march=native or not), so that a seed
# names one packing (the relaxation is chaotic: one rounding apart, another packing).
target_compile_options(pfsinter_pack PRIVATE -Wall -Wextra -ffp-contract=off)

add_executable(pfsinter-pack ${CMAKE_SOURCE_DIR}/tools/pfsinter_pack.cpp)
target_link_libraries(pfsinter-pack PRIVATE pfsinter_pack pfsinter_lib)
target_compile_options(pfsinter-pack PRIVATE -Wall -Wextra -Wno-missing-field-initializers)
set_target_properties(pfsinter-pack PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# --- tests (names start with "pack_" so that `ctest -R pack_` selects them) ---
add_executable(pack_unit_tests
  ${CMAKE_SOURCE_DIR}/tests/contacts/petsc_main.cpp
  ${CMAKE_SOURCE_DIR}/tests/pack/test_pack_generator.cpp)
target_link_libraries(pack_unit_tests PRIVATE pfsinter_pack GTest::GTest)
target_compile_definitions(pack_unit_tests PRIVATE PFS_TEST_TMP="${CMAKE_BINARY_DIR}")
target_compile_options(pack_unit_tests PRIVATE -Wall -Wextra -Wno-missing-field-initializers)
pfs_add_mpi_test(pack_unit 1 $<TARGET_FILE:pack_unit_tests>)

# The tool from the command line: the file it writes (fraction, overlaps, one component,
# radii, bytes per seed), its one-line errors, and pfsinter reading the file.
add_test(NAME pack_cli
         COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tests/pack/test_pack_cli.py
                 $<TARGET_FILE:pfsinter-pack> ${CMAKE_BINARY_DIR}/pack_cli $<TARGET_FILE:pfsinter>)
set_tests_properties(pack_cli PROPERTIES TIMEOUT 300 ENVIRONMENT
  "PYTHONPATH=${CMAKE_SOURCE_DIR}/python;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1;MPIEXEC=${MPIEXEC_EXECUTABLE}")
