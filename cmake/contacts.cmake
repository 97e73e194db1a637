# The contact system: grain table, contact set + ownership (METIS), contact Mat + LSQR /
# linear fit, per-boundary field integrals, packings; the study tool and its tests.
add_library(pfsinter_contacts
  ${CMAKE_SOURCE_DIR}/src/grain_table.cpp
  ${CMAKE_SOURCE_DIR}/src/contacts.cpp
  ${CMAKE_SOURCE_DIR}/src/contact_solver.cpp
  ${CMAKE_SOURCE_DIR}/src/gb_integrals.cpp
  ${CMAKE_SOURCE_DIR}/src/packing.cpp)
target_include_directories(pfsinter_contacts PUBLIC ${CMAKE_SOURCE_DIR}/include ${METIS_INCLUDE_DIR})
target_link_libraries(pfsinter_contacts PUBLIC pfsinter_base PkgConfig::PETSC MPI::MPI_CXX ${METIS_LIBRARY})
target_compile_options(pfsinter_contacts PRIVATE -Wall -Wextra)

add_executable(pfsinter-contacts ${CMAKE_SOURCE_DIR}/tools/pfsinter_contacts.cpp)
target_link_libraries(pfsinter-contacts PRIVATE pfsinter_contacts)
target_compile_options(pfsinter-contacts PRIVATE -Wall -Wextra -Wno-missing-field-initializers)
set_target_properties(pfsinter-contacts PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# --- tests (names all contain "contact" so that `ctest -R contact` selects them) ---
# The DEM sphere packings the project carries (data/packings/README.md).
set(PFS_PACKINGS_DIR "${CMAKE_SOURCE_DIR}/data/packings")
set(PFS_CONTACT_TEST_DIR ${CMAKE_SOURCE_DIR}/tests/contacts)
find_package(LAPACK REQUIRED)  # the dense reference solve (dgelss) in the tests
add_executable(contacts_unit_tests
  ${PFS_CONTACT_TEST_DIR}/petsc_main.cpp
  ${PFS_CONTACT_TEST_DIR}/test_contact_solver.cpp
  ${PFS_CONTACT_TEST_DIR}/test_gb_integrals.cpp
  ${PFS_CONTACT_TEST_DIR}/test_packing.cpp)
target_link_libraries(contacts_unit_tests PRIVATE pfsinter_contacts GTest::GTest ${LAPACK_LIBRARIES})
target_compile_definitions(contacts_unit_tests PRIVATE
  PFS_PACKINGS_DIR="${PFS_PACKINGS_DIR}" PFS_TEST_TMP="${CMAKE_BINARY_DIR}")
target_compile_options(contacts_unit_tests PRIVATE -Wall -Wextra -Wno-missing-field-initializers)

pfs_add_mpi_test(contact_unit_1rank 1 $<TARGET_FILE:contacts_unit_tests>)
pfs_add_mpi_test(contact_unit_2ranks 2 $<TARGET_FILE:contacts_unit_tests>)

set(PFS_TOOL $<TARGET_FILE:pfsinter-contacts>)
set(PFS_TOOL_TEST ${PFS_CONTACT_TEST_DIR}/tool_test.sh)
# Regular lattices at σ = 0: both solutions exact.
foreach(lat square hex cubic)
  add_test(NAME contact_tool_lattice_${lat}
           COMMAND ${PFS_TOOL_TEST} rrmse ${PFS_TOOL} 1e-10 -lattice ${lat} -lattice_n 12 -xi_sigma 0)
endforeach()
# 1 and 2 ranks: same displacements and RRMSE, on a packing with one isolated grain.
add_test(NAME contact_tool_ranks
         COMMAND ${PFS_TOOL_TEST} ranks "${MPIEXEC_EXECUTABLE} --oversubscribe" ${PFS_TOOL}
                 -packing ${PFS_PACKINGS_DIR}/1037particles.cloud -xi_sigma 1 -seed 5 -contact_ksp_rtol 1e-14)
set_tests_properties(contact_tool_ranks PROPERTIES ENVIRONMENT
  "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")
# Bad input: one line on stderr naming the file/line or option, exit 1.
set(PFS_BAD ${PFS_CONTACT_TEST_DIR}/data)
add_test(NAME contact_bad_malformed_line COMMAND ${PFS_TOOL_TEST} error ${PFS_TOOL} "malformed.cloud:4: malformed" -packing ${PFS_BAD}/malformed.cloud)
add_test(NAME contact_bad_negative_radius COMMAND ${PFS_TOOL_TEST} error ${PFS_TOOL} "negative_radius.cloud:3: radius" -packing ${PFS_BAD}/negative_radius.cloud)
add_test(NAME contact_bad_no_contacts COMMAND ${PFS_TOOL_TEST} error ${PFS_TOOL} "has no contacts" -packing ${PFS_BAD}/no_contacts.cloud)
add_test(NAME contact_bad_negative_sigma COMMAND ${PFS_TOOL_TEST} error ${PFS_TOOL} "option -xi_sigma = -1 is out of range" -lattice square -xi_sigma -1)
add_test(NAME contact_bad_missing_file COMMAND ${PFS_TOOL_TEST} error ${PFS_TOOL} "cannot read packing file '/nonexistent.cloud'" -packing /nonexistent.cloud)
add_test(NAME contact_bad_unknown_option COMMAND ${PFS_TOOL_TEST} error ${PFS_TOOL} "unknown or unused option -xi_sigmaa" -lattice square -xi_sigmaa 1)
add_test(NAME contact_bad_no_input COMMAND ${PFS_TOOL_TEST} error ${PFS_TOOL} "give -packing FILE or -lattice")
add_test(NAME contact_bad_ksp_type COMMAND ${PFS_TOOL_TEST} error ${PFS_TOOL} "option -contact_ksp_type: .gmres. cannot solve the rectangular" -lattice square -contact_ksp_type gmres)
add_test(NAME contact_bad_pc_type COMMAND ${PFS_TOOL_TEST} error ${PFS_TOOL} "option -contact_pc_type: .jacobi. needs a square matrix" -lattice square -contact_pc_type jacobi)
