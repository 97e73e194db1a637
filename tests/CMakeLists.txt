# Unit tests (gtest inside PETSc) and end-to-end checks of the pfsinter program.
add_executable(pfsinter_unit unit/petsc_main.cpp unit/test_model.cpp unit/test_rhs.cpp
               unit/test_options.cpp
               unit/test_motion.cpp unit/test_phases.cpp
               unit/test_coordination.cpp unit/test_grid_fit.cpp unit/reference_mu_rate.cpp
               unit/test_diffusion_substeps.cpp unit/test_interface_lanes.cpp
               unit/test_sweep_shortcuts.cpp)
target_link_libraries(pfsinter_unit PRIVATE pfsinter_lib GTest::gtest)
add_test(NAME unit COMMAND pfsinter_unit)
pfs_add_mpi_test(unit_2ranks 2 $<TARGET_FILE:pfsinter_unit>)

# End-to-end physics and input checks: python scripts that run build/pfsinter.
set(PFS_PY /usr/bin/python3)
foreach(t IN ITEMS planar_interface gibbs_thomson gb_shrinkage two_particle ranks bad_input
                  translation motion relaxation_time chain projection mdi_step imex imex_reject diffusion_substeps packing_neck packing_mdi gb_response_interval checkpoint disk_full
                  series dense_equivalence third_phase sweep_lanes)
  add_test(NAME e2e_${t} COMMAND ${PFS_PY} ${CMAKE_CURRENT_SOURCE_DIR}/e2e/test_${t}.py
           $<TARGET_FILE:pfsinter> ${CMAKE_CURRENT_BINARY_DIR}/e2e_${t})
  set_tests_properties(e2e_${t} PROPERTIES ENVIRONMENT
    "PYTHONPATH=${CMAKE_SOURCE_DIR}/python;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;MPIEXEC=${MPIEXEC_EXECUTABLE}")
endforeach()
set_tests_properties(e2e_disk_full PROPERTIES SKIP_RETURN_CODE 77)
# 12 runs, the 3D packing's among them: about a minute on 2 idle cores, more on a shared machine.
set_tests_properties(e2e_dense_equivalence PROPERTIES TIMEOUT 900)
