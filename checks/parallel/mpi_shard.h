#pragma once
/// @file
/// Deterministic sharding of an indexed batch of work over MPI ranks (`mpirun -np N shoal ...`,
/// Slurm `srun`). Rank r of N evaluates the items i with i % N == r; the results are exchanged so
/// that every rank holds all of them in index order, so a search that decides its next batch from
/// the results takes the same path on every rank and the same path as a single process.
///
/// MPI is optional (CMake option SHOAL_MPI). Without it, or when the process was not started by
/// an MPI launcher, the job has one rank and every function here is a plain loop. MPI is
/// initialised only when a launcher's environment is present (OMPI_COMM_WORLD_SIZE, PMI_SIZE or
/// PMIX_RANK), so a plain `shoal` never starts the MPI runtime. No header of MPI is included here.

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace shoal::parallel {

/// Initialises MPI for the lifetime of the object when the process was started by an MPI
/// launcher (and shoal was built with SHOAL_MPI); finalises it on destruction. Create one, first
/// thing in main.
/// @throws std::runtime_error when a launcher started the process but MPI cannot be opened or
/// initialised: the rank must not run alone (it would repeat the whole job and write the same
/// files as the others).
class MpiSession {
 public:
  MpiSession(int* argc, char*** argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
};

/// This process's place in the job: rank 0 of 1 without MPI.
int Rank();
int Size();
inline bool IsRoot() { return Rank() == 0; }

/// True when shoal was built with MPI support (SHOAL_MPI).
bool BuiltWithMpi();

/// Whether rank `rank` of `size` evaluates item `index` (index % size == rank).
inline bool Owns(std::size_t index, int rank, int size) {
  return index % static_cast<std::size_t>(size) == static_cast<std::size_t>(rank);
}

/// Evaluates `evaluate(i)` for every i in [0, count) that this rank owns (on `local_map`, which
/// maps a list of indices to their results in the same order, for example over a thread pool),
/// and exchanges the results: every rank returns all `count` results in index order. The results
/// are opaque byte strings (serialise with a format that round-trips exactly). With one rank it
/// is `local_map` over all indices.
/// @throws std::runtime_error if the exchange fails.
std::vector<std::string> ShardedMap(
    std::size_t count,
    const std::function<std::vector<std::string>(const std::vector<std::size_t>&)>& local_map);

/// Logical OR of `value` over the ranks; every rank gets the same answer (a collective call: every
/// rank must make it). With one rank it returns `value`.
bool AnyRank(bool value);

/// The exchange alone: `mine` holds this rank's results for its owned indices in increasing
/// order; returns all `count` results in index order on every rank.
std::vector<std::string> AllGatherByIndex(std::size_t count, const std::vector<std::string>& mine);

}  // namespace shoal::parallel
