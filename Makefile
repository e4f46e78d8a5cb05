# Thin wrapper: `make demo` and `make test` are the whole set-up on a fresh Debian machine.
# Everything else is CMake (CMakePresets.json).

PACKAGES := cmake g++ clang libclang-rt-14-dev make pkg-config libeigen3-dev coinor-libipopt-dev libcgal-dev catch2 \
            librapidcheck-dev libbenchmark-dev libflint-arb-dev libyaml-cpp-dev libopenmpi-dev openmpi-bin \
            nlohmann-json3-dev libcli11-dev libmpfr-dev libgmp-dev libmpfi-dev clang-tidy clang-format \
            pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib libboost-dev coq libcoq-interval
JOBS ?= $(shell nproc)

.PHONY: all deps configure build demo test test-asan test-asan-full tidy format mutate prove fuzz fuzz-seeds clean

all: build

# Installs the Debian packages that are missing: with apt-get as root, otherwise it prints
# the exact command and stops.
deps:
	@missing=$$(for p in $(PACKAGES); do dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null | grep -q 'install ok installed' || echo $$p; done); \
	if [ -n "$$missing" ]; then \
	  if [ "$$(id -u)" = 0 ]; then \
	    echo "Installing missing packages:" $$missing; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing; \
	  else \
	    echo "Missing Debian packages. Run:"; \
	    echo "  sudo apt-get install -y" $$missing; \
	    exit 1; \
	  fi; \
	fi

configure: deps
	cmake --preset release

build: configure
	cmake --build --preset release -j $(JOBS)

# The main job (docs/report.md): on the five-vehicle MORPH formation S3, simulate (and S4 with the
# Ch. 6 realism), certify, search the worst case, check the geometry, tune, and compare the
# thesis's gains with the tuned gains in out/report.md; S1 and S2 are simulated beside it.
# Builds the tool and the Python package (build/python: PYTHONPATH=build/python /usr/bin/python3,
# docs/python.md). `make demo FULL=1` runs the heavier configuration (shoal report --full).
demo: configure
	cmake --build --preset release -j $(JOBS) --target shoal
	if [ -d build/python ]; then cmake --build --preset release -j $(JOBS) --target shoal_python; fi
	./build/bin/shoal report --out out --threads $(JOBS) $(if $(FULL),--full)
	./build/bin/shoal simulate S1 --out out/S1 > /dev/null
	./build/bin/shoal simulate S2 --out out/S2 > /dev/null

# All unit and property tests, plus a smoke run of every benchmark; clang-tidy on the files of
# the last commit; every C++ file as .clang-format formats it; then the unit and property tests
# under ASan and UBSan (test-asan). Any failure in any stage fails make test (docs/reliability.md).
test: build
	ctest --preset release -j $(JOBS)
	tools/tidy.sh HEAD~1
	tools/format.sh --check
	$(MAKE) --no-print-directory test-asan

# The unit and property suites under AddressSanitizer and UndefinedBehaviorSanitizer in the
# optimised `asan` preset (build-san/, -O1 with assertions), without the tests labelled
# sanitizer-heavy and with 20 cases per property (docs/reliability.md says which and why).
test-asan: deps
	cmake --preset asan
	cmake --build --preset asan -j $(JOBS)
	ctest --preset asan -j $(JOBS)

# Every unit and property test under the sanitizers, sanitizer-heavy ones and 100 cases per
# property included (slow: tens of minutes on two cores).
test-asan-full: deps
	cmake --preset asan
	cmake --build --preset asan -j $(JOBS)
	ctest --preset asan-full -j $(JOBS)

# Single-point mutants of the equation, certificate and search code (tools/mutate.py), each with
# the test that must kill it; run before a change to proofs/ lands (docs/reliability.md).
mutate: build
	python3 tools/mutate.py

# S1's Prop. 4.2 certificate with its whole leaf cover (1744 leaves) proved in Coq with
# CoqInterval: shoal export-coq writes the lemmas, coqc checks them (about 2.5 min and 1.8 GB on
# two cores; proofs/prop42.md). make test proves a small certificate's cover the same way.
prove: build
	./build/bin/shoal certify S1 --out out/prove/certificate-4.2.json
	./build/bin/shoal export-coq out/prove/certificate-4.2.json out/prove/coq --check

# clang-tidy (.clang-tidy) on the files changed since the merge base with main, committed or
# not; TIDY_ALL=1 for every file (tools/tidy.sh).
tidy: configure
	tools/tidy.sh

# Formats every tracked C++ file with clang-format (.clang-format: Google style, 100 columns).
format: deps
	tools/format.sh

# libFuzzer harnesses (tests/fuzz, clang only): each fuzzes for FUZZ_SECONDS (default 60 s,
# so 5 minutes for the five), growing build-fuzz/corpus/; docs/reliability.md.
FUZZ_SECONDS ?= 60
fuzz: deps
	cmake --preset fuzz
	cmake --build --preset fuzz -j $(JOBS)
	tests/fuzz/run.sh fuzz $(FUZZ_SECONDS)

# Each harness over its seed corpus only (the bad-input corpus, docs/scenarios, tests/fuzz/seeds).
fuzz-seeds: deps
	cmake --preset fuzz
	cmake --build --preset fuzz -j $(JOBS)
	tests/fuzz/run.sh seeds

clean:
	rm -rf build build-asan build-san build-fuzz out
