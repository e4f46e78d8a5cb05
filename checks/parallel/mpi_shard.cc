#include "checks/parallel/mpi_shard.h"

#include <cstdint>
#include <cstdlib>
#include <limits>
#include <stdexcept>

#ifdef SHOAL_HAVE_MPI
#include <mpi.h>
#endif

// The MPI calls go through the profiling names PMPI_* (the standard gives every MPI_ function a
// PMPI_ twin): Debian's sequential MUMPS, which Ipopt links, exports stub C symbols MPI_Init,
// MPI_Comm_rank and MPI_Finalize that would otherwise shadow OpenMPI's, so MPI_Init would do
// nothing and MPI_Comm_size would fail. It exports no PMPI_ symbol.

namespace shoal::parallel {

namespace {

int g_rank = 0;
int g_size = 1;
bool g_initialised = false;  // by us (so we finalise)

// A launcher's environment: OpenMPI's mpirun, PMI-1/2 (Slurm srun --mpi=pmi2, MPICH) or PMIx
// (srun --mpi=pmix, OpenMPI 4/5).
bool StartedByLauncher() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") != nullptr || std::getenv("PMI_SIZE") != nullptr ||
         std::getenv("PMIX_RANK") != nullptr;
}

// Number of indices in [0, count) owned by `rank` of `size`.
std::size_t OwnedCount(std::size_t count, int rank, int size) {
  const auto s = static_cast<std::size_t>(size);
  const auto r = static_cast<std::size_t>(rank);
  return count / s + (r < count % s ? 1 : 0);
}

#ifdef SHOAL_HAVE_MPI
void Check(int code, const char* what) {
  if (code != MPI_SUCCESS) throw std::runtime_error(std::string("MPI: ") + what + " failed");
}

int ToInt(std::size_t n, const char* what) {
  if (n > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    throw std::runtime_error(std::string("MPI: ") + what + " exceeds 2^31 bytes");
  }
  return static_cast<int>(n);
}
#endif

}  // namespace

MpiSession::MpiSession([[maybe_unused]] int* argc, [[maybe_unused]] char*** argv) {
#ifdef SHOAL_HAVE_MPI
  int already = 0;
  PMPI_Initialized(&already);
  if (!already && StartedByLauncher()) {
    if (PMPI_Init(argc, argv) != MPI_SUCCESS) return;
    g_initialised = true;
  }
  if (g_initialised || already) {
    PMPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
    PMPI_Comm_size(MPI_COMM_WORLD, &g_size);
  }
#endif
}

MpiSession::~MpiSession() {
#ifdef SHOAL_HAVE_MPI
  if (g_initialised) {
    int finalised = 0;
    PMPI_Finalized(&finalised);
    if (!finalised) PMPI_Finalize();
    g_initialised = false;
  }
#endif
  g_rank = 0;
  g_size = 1;
}

int Rank() { return g_rank; }
int Size() { return g_size; }

bool BuiltWithMpi() {
#ifdef SHOAL_HAVE_MPI
  return true;
#else
  return false;
#endif
}

std::vector<std::string> AllGatherByIndex(std::size_t count, const std::vector<std::string>& mine) {
  if (mine.size() != OwnedCount(count, g_rank, g_size)) {
    throw std::runtime_error("AllGatherByIndex: this rank holds " + std::to_string(mine.size()) +
                             " results, owns " + std::to_string(OwnedCount(count, g_rank, g_size)));
  }
  if (g_size == 1) return mine;
#ifdef SHOAL_HAVE_MPI
  // 1. Every rank's result lengths (the item counts per rank are known to all).
  std::vector<std::uint64_t> my_lengths;
  std::string my_bytes;
  for (const std::string& s : mine) {
    my_lengths.push_back(s.size());
    my_bytes += s;
  }
  std::vector<int> item_counts(static_cast<std::size_t>(g_size)),
      item_offsets(static_cast<std::size_t>(g_size));
  for (int r = 0, offset = 0; r < g_size; ++r) {
    item_counts[static_cast<std::size_t>(r)] = ToInt(OwnedCount(count, r, g_size), "item count");
    item_offsets[static_cast<std::size_t>(r)] = offset;
    offset += item_counts[static_cast<std::size_t>(r)];
  }
  std::vector<std::uint64_t> lengths(count);
  Check(PMPI_Allgatherv(my_lengths.data(), ToInt(my_lengths.size(), "item count"), MPI_UINT64_T,
                        lengths.data(), item_counts.data(), item_offsets.data(), MPI_UINT64_T,
                        MPI_COMM_WORLD),
        "MPI_Allgatherv of the result lengths");
  // 2. The bytes, rank by rank.
  std::vector<int> byte_counts(static_cast<std::size_t>(g_size)),
      byte_offsets(static_cast<std::size_t>(g_size));
  std::size_t total = 0;
  for (int r = 0; r < g_size; ++r) {
    std::size_t bytes = 0;
    const auto ur = static_cast<std::size_t>(r);
    for (int k = 0; k < item_counts[ur]; ++k)
      bytes += lengths[static_cast<std::size_t>(item_offsets[ur] + k)];
    byte_counts[ur] = ToInt(bytes, "results of one rank");
    byte_offsets[ur] = ToInt(total, "results");
    total += bytes;
  }
  ToInt(total, "results");
  std::string all(total, '\0');
  Check(PMPI_Allgatherv(my_bytes.data(), ToInt(my_bytes.size(), "results"), MPI_CHAR, all.data(),
                        byte_counts.data(), byte_offsets.data(), MPI_CHAR, MPI_COMM_WORLD),
        "MPI_Allgatherv of the results");
  // 3. Rank-major order back to index order: rank r's k-th item is index r + k * size.
  std::vector<std::string> out(count);
  std::size_t position = 0;
  for (int r = 0; r < g_size; ++r) {
    const auto ur = static_cast<std::size_t>(r);
    for (int k = 0; k < item_counts[ur]; ++k) {
      const std::size_t length = lengths[static_cast<std::size_t>(item_offsets[ur] + k)];
      out[ur + static_cast<std::size_t>(k) * static_cast<std::size_t>(g_size)] =
          all.substr(position, length);
      position += length;
    }
  }
  return out;
#else
  throw std::runtime_error("AllGatherByIndex: more than one rank without MPI");
#endif
}

bool AnyRank(bool value) {
  if (g_size == 1) return value;
#ifdef SHOAL_HAVE_MPI
  int mine = value ? 1 : 0, any = 0;
  Check(PMPI_Allreduce(&mine, &any, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD), "MPI_Allreduce");
  return any != 0;
#else
  return value;
#endif
}

std::vector<std::string> ShardedMap(
    std::size_t count,
    const std::function<std::vector<std::string>(const std::vector<std::size_t>&)>& local_map) {
  std::vector<std::size_t> owned;
  for (std::size_t i = 0; i < count; ++i) {
    if (Owns(i, g_rank, g_size)) owned.push_back(i);
  }
  std::vector<std::string> mine = local_map(owned);
  if (mine.size() != owned.size()) {
    throw std::runtime_error("ShardedMap: local_map returned " + std::to_string(mine.size()) +
                             " results for " + std::to_string(owned.size()) + " indices");
  }
  return AllGatherByIndex(count, mine);
}

}  // namespace shoal::parallel
