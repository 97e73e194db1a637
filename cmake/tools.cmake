# User tooling: the options reference generator and the tests of the python tools
# (sweeps, figures, ParaView). Included from the top-level CMakeLists.txt.

# docs/options.md from the one options table; no PETSc initialisation needed.
add_executable(pfsinter-options-doc ${CMAKE_SOURCE_DIR}/tools/pfsinter_options_doc.cpp)
target_link_libraries(pfsinter-options-doc PRIVATE pfsinter_lib)
target_compile_options(pfsinter-options-doc PRIVATE -Wall -Wextra)
set_target_properties(pfsinter-options-doc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

set(PFS_TOOLS_TEST_DIR ${CMAKE_SOURCE_DIR}/tests/tools)
set(PFS_TOOLS_PY /usr/bin/python3)
set(PFS_TOOLS_ENV
  "PYTHONPATH=${CMAKE_SOURCE_DIR}/python;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1;MPIEXEC=${MPIEXEC_EXECUTABLE}")

# The committed reference equals what the table generates now.
add_test(NAME options_doc_fresh
         COMMAND pfsinter-options-doc --check ${CMAKE_SOURCE_DIR}/docs/options.md)
# The check itself: catches a changed line, names scripts/gen-docs, and the doc covers
# every option `pfsinter -help` lists.
add_test(NAME options_doc_check
         COMMAND ${PFS_TOOLS_PY} ${PFS_TOOLS_TEST_DIR}/test_options_doc.py
                 $<TARGET_FILE:pfsinter-options-doc> $<TARGET_FILE:pfsinter>
                 ${CMAKE_CURRENT_BINARY_DIR}/tools_options_doc)

# Python tools against real (small) runs of the program.
foreach(t IN ITEMS atomic cli_errors sweep compare python_figures necks paraview_render
                  response_interval_table rve_study_tables)
  add_test(NAME ${t}
           COMMAND ${PFS_TOOLS_PY} ${PFS_TOOLS_TEST_DIR}/test_${t}.py
                   $<TARGET_FILE:pfsinter> ${CMAKE_CURRENT_BINARY_DIR}/tools_${t})
  set_tests_properties(${t} PROPERTIES ENVIRONMENT "${PFS_TOOLS_ENV}" TIMEOUT 300)
endforeach()
set_tests_properties(options_doc_check PROPERTIES ENVIRONMENT "${PFS_TOOLS_ENV}")
# No pvpython: the test says so and exits 77, which ctest reports as skipped.
set_tests_properties(paraview_render PROPERTIES SKIP_RETURN_CODE 77)

# The checkout stands alone: no tracked file refers to a folder beside it (skipped outside git).
add_test(NAME standalone_refs
         COMMAND ${PFS_TOOLS_PY} ${PFS_TOOLS_TEST_DIR}/test_standalone_refs.py ${CMAKE_SOURCE_DIR})
set_tests_properties(standalone_refs PROPERTIES SKIP_RETURN_CODE 77)
