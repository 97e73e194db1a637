# pfsinter-pack (issue 15): random dense sphere packings (green bodies) for -scene packing;
# the generator in a small library so that the unit tests call its pieces.
add_library(pfsinter_pack ${CMAKE_SOURCE_DIR}/src/pack_generator.cpp)
target_link_libraries(pfsinter_pack PUBLIC pfsinter_contacts)
# No FMA contraction: the same bits on every x86-64 (-march=native or not), so that a seed
# names one packing (the relaxation is chaotic: one rounding apart, another packing).
target_compile_options(pfsinter_pack PRIVATE -Wall -Wextra -ffp-contract=off)

# --- tests (names start with "pack_" so that `ctest -R pack_` selects them) ---
add_executable(pack_unit_tests
  ${CMAKE_SOURCE_DIR}/tests/contacts/petsc_main.cpp
  ${CMAKE_SOURCE_DIR}/tests/pack/test_pack_generator.cpp)
target_link_libraries(pack_unit_tests PRIVATE pfsinter_pack GTest::GTest)
target_compile_definitions(pack_unit_tests PRIVATE PFS_TEST_TMP="${CMAKE_BINARY_DIR}")
target_compile_options(pack_unit_tests PRIVATE -Wall -Wextra -Wno-missing-field-initializers)
pfs_add_mpi_test(pack_unit 1 $<TARGET_FILE:pack_unit_tests>)
