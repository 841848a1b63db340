# Front door: `make run` renders the default scene across MPI ranks, `make test` tests.
BUILD ?= build
JOBS ?= $(shell nproc)
NP ?= $(shell nproc)
MPIRUN ?= mpirun
# WERROR=ON makes every compiler warning an error (CI builds so).
WERROR ?= OFF
export OMPI_ALLOW_RUN_AS_ROOT ?= 1
export OMPI_ALLOW_RUN_AS_ROOT_CONFIRM ?= 1

.PHONY: all build deps run test test-loaded test-slurm test-corpus test-tachyon test-sanitize install deb bench bench-peers fuzz format format-check clean

all: build

deps:
	@scripts/install-deps.sh

$(BUILD)/build.ninja: CMakeLists.txt | deps
	@cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release -DROWTRACE_WERROR=$(WERROR) >/dev/null

build: deps $(BUILD)/build.ninja
	@cmake --build $(BUILD) -j $(JOBS)

# Shared memory and TCP only: skipping OpenMPI's UCX/OFI probes cuts its start-up by half.
MPIFLAGS ?= --mca pml ob1 --mca btl vader,self,tcp --mca mtl ^ofi
run: build
	@mkdir -p out
	$(MPIRUN) --oversubscribe --bind-to none $(MPIFLAGS) -np $(NP) $(BUILD)/rowtrace render whitted --aa 4 \
	  -o out/whitted.png --report out/whitted.json
	@echo "image: $(CURDIR)/out/whitted.png (report: $(CURDIR)/out/whitted.json)"

test: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# The suite with stress-ng keeping every core busy beside it, LOADED_RUNS times in a row
# (CI runs it once; a change to a test that races a signal or a timer should pass 3).
LOADED_RUNS ?= 1
test-loaded: build
	@scripts/install-deps.sh loaded
	@scripts/test-loaded.sh $(BUILD) $(LOADED_RUNS)

# tests/slurm.sh starts and stops a one-node Slurm of its own; this installs Slurm first.
test-slurm: build
	@scripts/install-deps.sh slurm
	@cd $(BUILD) && ctest --output-on-failure -R '^cli\.slurm$$'

# tests/obj_corpus.sh renders every OBJ of Debian's assimp-testmodels (it skips without
# them, as in `make test`); this installs them first.
test-corpus: build
	@scripts/install-deps.sh corpus
	@cd $(BUILD) && ctest --output-on-failure -R '^cli\.obj_corpus$$'

# tests/tachyon_examples.sh renders every example scene of Debian's tachyon-doc with both
# rowtrace and Tachyon (it skips without them, as in `make test`); this installs them first.
test-tachyon: build
	@scripts/install-deps.sh tachyon
	@cd $(BUILD) && ctest --output-on-failure -R '^cli\.tachyon_examples$$'

# make install PREFIX=DIR: the binary, scenes, job scripts, docs and man page.
PREFIX ?= /usr/local
install: build
	@cmake --install $(BUILD) --prefix $(PREFIX)

# A Debian package of a portable build (no -march=native: the nodes may be older than
# this machine): build-deb/rowtrace_VERSION_ARCH.deb.
deb: deps
	@cmake -S . -B build-deb -G Ninja -DCMAKE_BUILD_TYPE=Release -DROWTRACE_NATIVE=OFF -DROWTRACE_WERROR=$(WERROR) >/dev/null
	@cmake --build build-deb -j $(JOBS) --target rowtrace manpage
	@cd build-deb && cpack -G DEB >/dev/null && ls $(CURDIR)/build-deb/rowtrace_*.deb

test-sanitize: deps
	@cmake -S . -B build-sanitize -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DROWTRACE_SANITIZE=ON \
	  -DROWTRACE_WERROR=$(WERROR) >/dev/null
	@cmake --build build-sanitize -j $(JOBS)
	@cd build-sanitize && ASAN_OPTIONS=detect_leaks=0 ctest --output-on-failure -j $(JOBS)

# The C++ sources in .clang-format's style (Google's, 100 columns): `make format` applies
# it, `make format-check` (CI) fails on any file that differs.
FORMAT_FILES = $(shell git ls-files 'src/*.cpp' 'src/*.h' 'bench/*.cpp' 'fuzz/*.cpp')
format:
	@scripts/install-deps.sh format
	@clang-format -i $(FORMAT_FILES)

format-check:
	@scripts/install-deps.sh format
	@clang-format --dry-run -Werror $(FORMAT_FILES) && echo "format: $(words $(FORMAT_FILES)) files as .clang-format says"

bench: build
	@scripts/install-deps.sh bench tachyon
	@bench/run-benchmarks.sh $(BUILD)

# rowtrace against Tachyon and POV-Ray, side by side (docs/bench/peers.md); PEERS_FLAGS=--quick to try it.
bench-peers: build
	@scripts/install-deps.sh peers
	@bench/peers.sh $(BUILD) $(PEERS_FLAGS)
	@bench/peers-quality.sh $(BUILD) $(PEERS_FLAGS)
	@bench/assemble.sh

# Each harness runs FUZZ_SECONDS on one core, seeded with fuzz/seeds and the SPD scenes;
# new inputs go to build-fuzz/corpus, crashes to build-fuzz/crash-*. tachyon takes
# tachyon-doc's example scenes as seeds too, where they are installed. texture decodes image
# files, scene_wire the scene message that workers receive.
FUZZ_SECONDS ?= 60
FUZZ_HARNESSES ?= nff obj json tachyon texture scene_wire
fuzz:
	@scripts/install-deps.sh fuzz
	@cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
	  -DROWTRACE_NATIVE=OFF -DROWTRACE_FUZZ=ON >/dev/null
	@cmake --build build-fuzz -j $(JOBS) --target $(addprefix fuzz_,$(FUZZ_HARNESSES))
	@set -e; for h in $(FUZZ_HARNESSES); do \
	  mkdir -p build-fuzz/corpus/$$h; \
	  seeds="fuzz/seeds/$$h"; if [ $$h = nff ]; then seeds="$$seeds scenes/spd"; fi; \
	  tachyon_scenes=/usr/share/doc/tachyon/examples/scenes; \
	  if [ $$h = tachyon ] && [ -d $$tachyon_scenes ]; then seeds="$$seeds $$tachyon_scenes"; fi; \
	  echo "fuzz_$$h: $(FUZZ_SECONDS) s"; \
	  build-fuzz/fuzz/fuzz_$$h -max_total_time=$(FUZZ_SECONDS) -timeout=10 -rss_limit_mb=2048 \
	    -max_len=262144 -print_final_stats=1 -artifact_prefix=build-fuzz/crash-$$h- \
	    build-fuzz/corpus/$$h $$seeds; \
	done

clean:
	rm -rf $(BUILD) build-sanitize build-fuzz build-deb build-peers
