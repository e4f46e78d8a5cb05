#include "checks/parallel/mpi_shard.h"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>

#ifdef SHOAL_HAVE_MPI
// The C API only: no MPI C++ bindings (deprecated; OpenMPI's would need libmpi_cxx).
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#ifdef SHOAL_MPI_LIBRARY
#include <dlfcn.h>
#endif
#endif

// The MPI calls go through the profiling names PMPI_* (the standard gives every MPI_ function a
// PMPI_ twin): Debian's sequential MUMPS, which Ipopt links, exports stub C symbols MPI_Init,
// MPI_Comm_rank and MPI_Finalize that would otherwise shadow OpenMPI's, so MPI_Init would do
// nothing and MPI_Comm_size would fail. It exports no PMPI_ symbol.
//
// With SHOAL_MPI_LIBRARY (OpenMPI, checks/parallel/CMakeLists.txt) the tool does not link MPI:
// the library is opened (dlopen, RTLD_GLOBAL for OpenMPI's own plugins) only in a process a
// launcher started, or used when the process already holds it (a program that links MPI and
// constructs an MpiSession), and the functions and OpenMPI's predefined handles
// (MPI_COMM_WORLD is &ompi_mpi_comm_world, ...) are looked up by name. Every other run starts
// without OpenMPI's eight libraries.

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
// The MPI functions and handles the sharding uses.
struct MpiApi {
  int (*initialized)(int*) = nullptr;
  int (*init)(int*, char***) = nullptr;
  int (*finalized)(int*) = nullptr;
  int (*finalize)() = nullptr;
  int (*comm_rank)(MPI_Comm, int*) = nullptr;
  int (*comm_size)(MPI_Comm, int*) = nullptr;
  int (*allgatherv)(const void*, int, MPI_Datatype, void*, const int*, const int*, MPI_Datatype,
                    MPI_Comm) = nullptr;
  int (*allreduce)(const void*, void*, int, MPI_Datatype, MPI_Op, MPI_Comm) = nullptr;
  MPI_Comm comm_world{};
  MPI_Datatype char_type{};
  MPI_Datatype int_type{};
  MPI_Datatype uint64_type{};
  MPI_Op max_op{};
};
MpiApi g_mpi;
bool g_mpi_loaded = false;

// The API's types are the header's prototypes (a mismatch would be undefined behaviour through
// the pointers).
static_assert(std::is_same_v<decltype(MpiApi::initialized), decltype(&PMPI_Initialized)>);
static_assert(std::is_same_v<decltype(MpiApi::init), decltype(&PMPI_Init)>);
static_assert(std::is_same_v<decltype(MpiApi::finalized), decltype(&PMPI_Finalized)>);
static_assert(std::is_same_v<decltype(MpiApi::finalize), decltype(&PMPI_Finalize)>);
static_assert(std::is_same_v<decltype(MpiApi::comm_rank), decltype(&PMPI_Comm_rank)>);
static_assert(std::is_same_v<decltype(MpiApi::comm_size), decltype(&PMPI_Comm_size)>);
static_assert(std::is_same_v<decltype(MpiApi::allgatherv), decltype(&PMPI_Allgatherv)>);
static_assert(std::is_same_v<decltype(MpiApi::allreduce), decltype(&PMPI_Allreduce)>);

#ifdef SHOAL_MPI_LIBRARY
template <typename F>
bool Symbol(void* library, const char* name, F* out) {
  void* p = dlsym(library, name);
  *out = reinterpret_cast<F>(p);  // dlsym returns a function as void*
  return p != nullptr;
}
// A predefined handle is the address of a global of libmpi (OMPI_PREDEFINED_GLOBAL(type, name)
// is static_cast<type>(static_cast<void*>(&name))). The global definition first: a program that
// links MPI itself may hold a copy of the object (a copy relocation) that libmpi then uses too.
template <typename Handle>
bool Predefined(void* library, const char* name, Handle* out) {
  void* p = dlsym(RTLD_DEFAULT, name);
  if (p == nullptr) p = dlsym(library, name);
  *out = static_cast<Handle>(p);
  return p != nullptr;
}

// libmpi already in the process (found by its soname, whatever file it came from), or, in a
// launched process, opened: by its soname (the loader's search, LD_LIBRARY_PATH included), then
// by the path found at configure time. RTLD_GLOBAL: OpenMPI's plugins resolve against it.
void* OpenMpiLibrary(bool launched, std::string* why) {
  if (void* loaded = dlopen(SHOAL_MPI_SONAME, RTLD_NOW | RTLD_NOLOAD)) return loaded;
  if (!launched) return nullptr;
  if (void* opened = dlopen(SHOAL_MPI_SONAME, RTLD_NOW | RTLD_GLOBAL)) return opened;
  const char* by_name = dlerror();
  *why = by_name == nullptr ? SHOAL_MPI_SONAME : by_name;
  if (void* opened = dlopen(SHOAL_MPI_LIBRARY, RTLD_NOW | RTLD_GLOBAL)) return opened;
  const char* by_path = dlerror();
  *why += std::string("; ") + (by_path == nullptr ? SHOAL_MPI_LIBRARY : by_path);
  return nullptr;
}
#endif

// Loads the MPI API: in a launched process the library is opened, otherwise only one already
// in the process is used. False when there is none; *why says why when one was needed.
bool LoadMpi(bool launched, std::string* why) {
  if (g_mpi_loaded) return true;
#ifdef SHOAL_MPI_LIBRARY
  void* library = OpenMpiLibrary(launched, why);
  if (library == nullptr) return false;
  MpiApi api;
  const bool all = Symbol(library, "PMPI_Initialized", &api.initialized) &&
                   Symbol(library, "PMPI_Init", &api.init) &&
                   Symbol(library, "PMPI_Finalized", &api.finalized) &&
                   Symbol(library, "PMPI_Finalize", &api.finalize) &&
                   Symbol(library, "PMPI_Comm_rank", &api.comm_rank) &&
                   Symbol(library, "PMPI_Comm_size", &api.comm_size) &&
                   Symbol(library, "PMPI_Allgatherv", &api.allgatherv) &&
                   Symbol(library, "PMPI_Allreduce", &api.allreduce) &&
                   Predefined(library, "ompi_mpi_comm_world", &api.comm_world) &&
                   Predefined(library, "ompi_mpi_char", &api.char_type) &&
                   Predefined(library, "ompi_mpi_int", &api.int_type) &&
                   Predefined(library, "ompi_mpi_uint64_t", &api.uint64_type) &&
                   Predefined(library, "ompi_mpi_op_max", &api.max_op);
  if (!all) {
    const char* error = dlerror();
    *why = std::string(SHOAL_MPI_SONAME) + " lacks a symbol" +
           (error == nullptr ? std::string() : std::string(" (") + error + ")");
    return false;
  }
  g_mpi = api;
#else
  static_cast<void>(launched);
  static_cast<void>(why);
  g_mpi.initialized = &PMPI_Initialized;
  g_mpi.init = &PMPI_Init;
  g_mpi.finalized = &PMPI_Finalized;
  g_mpi.finalize = &PMPI_Finalize;
  g_mpi.comm_rank = &PMPI_Comm_rank;
  g_mpi.comm_size = &PMPI_Comm_size;
  g_mpi.allgatherv = &PMPI_Allgatherv;
  g_mpi.allreduce = &PMPI_Allreduce;
  g_mpi.comm_world = MPI_COMM_WORLD;
  g_mpi.char_type = MPI_CHAR;
  g_mpi.int_type = MPI_INT;
  g_mpi.uint64_type = MPI_UINT64_T;
  g_mpi.max_op = MPI_MAX;
#endif
  g_mpi_loaded = true;
  return true;
}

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
  const bool launched = StartedByLauncher();
  // A rank that cannot join its job must not run alone: it would repeat the whole job and write
  // the same files as the others.
  const std::string alone =
      ": the process was started by an MPI launcher and cannot run as one rank of the job";
  std::string why;
  if (!LoadMpi(launched, &why)) {
    if (launched) throw std::runtime_error("MPI: cannot open " + why + alone);
    return;
  }
  int already = 0;
  g_mpi.initialized(&already);
  if (!already && launched) {
    if (g_mpi.init(argc, argv) != MPI_SUCCESS) throw std::runtime_error("MPI_Init failed" + alone);
    g_initialised = true;
  }
  if (g_initialised || already) {
    g_mpi.comm_rank(g_mpi.comm_world, &g_rank);
    g_mpi.comm_size(g_mpi.comm_world, &g_size);
  }
#endif
}

MpiSession::~MpiSession() {
#ifdef SHOAL_HAVE_MPI
  if (g_initialised) {
    int finalised = 0;
    g_mpi.finalized(&finalised);
    if (!finalised) g_mpi.finalize();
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
  Check(g_mpi.allgatherv(my_lengths.data(), ToInt(my_lengths.size(), "item count"),
                         g_mpi.uint64_type, lengths.data(), item_counts.data(), item_offsets.data(),
                         g_mpi.uint64_type, g_mpi.comm_world),
        "MPI_Allgatherv of the result lengths");
  // 2. The bytes, rank by rank.
  std::vector<int> byte_counts(static_cast<std::size_t>(g_size)),
      byte_offsets(static_cast<std::size_t>(g_size));
  std::size_t total = 0;
  for (int r = 0; r < g_size; ++r) {
    std::size_t bytes = 0;
    const auto ur = static_cast<std::size_t>(r);
    for (int k = 0; k < item_counts[ur]; ++k)
      bytes += lengths[static_cast<std::size_t>(item_offsets[ur]) + static_cast<std::size_t>(k)];
    byte_counts[ur] = ToInt(bytes, "results of one rank");
    byte_offsets[ur] = ToInt(total, "results");
    total += bytes;
  }
  ToInt(total, "results");
  std::string all(total, '\0');
  Check(g_mpi.allgatherv(my_bytes.data(), ToInt(my_bytes.size(), "results"), g_mpi.char_type,
                         all.data(), byte_counts.data(), byte_offsets.data(), g_mpi.char_type,
                         g_mpi.comm_world),
        "MPI_Allgatherv of the results");
  // 3. Rank-major order back to index order: rank r's k-th item is index r + k * size.
  std::vector<std::string> out(count);
  std::size_t position = 0;
  for (int r = 0; r < g_size; ++r) {
    const auto ur = static_cast<std::size_t>(r);
    for (int k = 0; k < item_counts[ur]; ++k) {
      const std::size_t length =
          lengths[static_cast<std::size_t>(item_offsets[ur]) + static_cast<std::size_t>(k)];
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
  Check(g_mpi.allreduce(&mine, &any, 1, g_mpi.int_type, g_mpi.max_op, g_mpi.comm_world),
        "MPI_Allreduce");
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
