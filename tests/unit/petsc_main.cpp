// gtest entry point inside PetscInitialize/Finalize, so tests can build DMDAs and Vecs.
#include <gtest/gtest.h>
#include <petscsys.h>

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  if (PetscInitialize(&argc, &argv, nullptr, nullptr)) return 2;
  const int rc = RUN_ALL_TESTS();
  PetscFinalize();
  return rc;
}
