// gtest main under PETSc: every test may create PETSc objects on PETSC_COMM_WORLD, and the
// same binary runs on 1 and 2 ranks (each rank runs every test, in the same order).
#include <gtest/gtest.h>
#include <petscsys.h>

#include <cstdio>

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  if (PetscInitialize(&argc, &argv, nullptr, nullptr)) return 1;
  int rank = 0;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  if (rank != 0) {  // one report is enough; a failure elsewhere is named below
    auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
    delete listeners.Release(listeners.default_result_printer());
  }
  const int rc = RUN_ALL_TESTS();
  if (rc != 0 && rank != 0) {
    const auto* u = ::testing::UnitTest::GetInstance();
    for (int i = 0; i < u->total_test_suite_count(); ++i)
      for (int j = 0; j < u->GetTestSuite(i)->total_test_count(); ++j) {
        const auto* t = u->GetTestSuite(i)->GetTestInfo(j);
        if (t->result()->Failed())
          std::fprintf(stderr, "rank %d: FAILED %s.%s\n", rank, t->test_suite_name(), t->name());
      }
  }
  PetscFinalize();
  return rc;
}
