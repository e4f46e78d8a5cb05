// The libFuzzer harnesses of tests/fuzz without libFuzzer: each input file (or every file under
// a folder) runs once through a harness. `make test` runs every harness over its seed corpus
// this way (ctest fuzz_seeds.<harness>), in the release and the sanitizer stage; a harness
// reports a finding by a trap or a sanitizer report, which ends the process non-zero.
//   fuzz_replay <harness> <file or folder>...
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int ShoalFuzz_scenario(const std::uint8_t* data, std::size_t size);
extern "C" int ShoalFuzz_certificate(const std::uint8_t* data, std::size_t size);
#ifndef SHOAL_NO_MEASUREMENTS_HARNESS
extern "C" int ShoalFuzz_measurements(const std::uint8_t* data, std::size_t size);
#endif
extern "C" int ShoalFuzz_set(const std::uint8_t* data, std::size_t size);
extern "C" int ShoalFuzz_recheck(const std::uint8_t* data, std::size_t size);

namespace {

using Harness = int (*)(const std::uint8_t*, std::size_t);

struct Named {
  const char* name;
  Harness harness;
};

constexpr Named kHarnesses[] = {{"scenario", ShoalFuzz_scenario},
                                {"certificate", ShoalFuzz_certificate},
#ifndef SHOAL_NO_MEASUREMENTS_HARNESS
                                {"measurements", ShoalFuzz_measurements},
#endif
                                {"set", ShoalFuzz_set},
                                {"recheck", ShoalFuzz_recheck}};

int Run(Harness harness, const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                                std::istreambuf_iterator<char>());
  return harness(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(
        stderr,
        "usage: fuzz_replay <scenario|certificate|measurements|set|recheck> <file or folder>...\n");
    return 2;
  }
  Harness harness = nullptr;
  for (const Named& n : kHarnesses) {
    if (std::string(argv[1]) == n.name) harness = n.harness;
  }
  if (harness == nullptr) {
    std::fprintf(stderr, "fuzz_replay: no harness named '%s'\n", argv[1]);
    return 2;
  }
  long inputs = 0;
  for (int i = 2; i < argc; ++i) {
    const std::filesystem::path path(argv[i]);
    if (std::filesystem::is_directory(path)) {
      for (const auto& e : std::filesystem::recursive_directory_iterator(path)) {
        if (!e.is_regular_file()) continue;
        Run(harness, e.path());
        ++inputs;
      }
    } else if (std::filesystem::is_regular_file(path)) {
      Run(harness, path);
      ++inputs;
    } else {
      std::fprintf(stderr, "fuzz_replay: %s is not a file or folder\n", argv[i]);
      return 2;
    }
  }
  if (inputs == 0) {
    std::fprintf(stderr, "fuzz_replay: no input files\n");
    return 2;
  }
  std::printf("fuzz_replay %s: %ld inputs, no finding\n", argv[1], inputs);
  return 0;
}
