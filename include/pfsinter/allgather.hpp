// Every rank's array, concatenated in rank order on every rank (MPI_Allgatherv with the counts
// exchanged first): the pattern behind the replicated contact and pair lists.
#pragma once
#include <petscsys.h>

#include <vector>

namespace pfs {

// `type` is the MPI datatype of T (MPI_DOUBLE, MPI_LONG_LONG, ...).
template <class T>
PetscErrorCode allgather_concat(MPI_Comm comm, const std::vector<T>& mine, MPI_Datatype type,
                                std::vector<T>* all) {
  PetscFunctionBeginUser;
  int size = 1;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  int n = static_cast<int>(mine.size());
  std::vector<int> counts(size), offs(size, 0);
  PetscCallMPI(MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, comm));
  for (int r = 1; r < size; ++r) offs[r] = offs[r - 1] + counts[r - 1];
  all->resize(static_cast<size_t>(offs[size - 1] + counts[size - 1]));
  PetscCallMPI(MPI_Allgatherv(mine.data(), n, type, all->data(), counts.data(), offs.data(), type, comm));
  PetscFunctionReturn(0);
}

}  // namespace pfs
