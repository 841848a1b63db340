# Front door: `make run` renders the default scene across MPI ranks, `make test` tests.
BUILD ?= build
JOBS ?= $(shell nproc)
NP ?= $(shell nproc)
MPIRUN ?= mpirun
export OMPI_ALLOW_RUN_AS_ROOT ?= 1
export OMPI_ALLOW_RUN_AS_ROOT_CONFIRM ?= 1

.PHONY: all build deps run test test-sanitize bench bench-peers fuzz clean

all: build

deps:
	@scripts/install-deps.sh

$(BUILD)/build.ninja: CMakeLists.txt | deps
	@cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null

build: deps $(BUILD)/build.ninja
	@cmake --build $(BUILD) -j $(JOBS)

run: build
	@mkdir -p out
	$(MPIRUN) --oversubscribe --bind-to none -np $(NP) $(BUILD)/rowtrace render whitted --aa 4 -o out/whitted.png --report out/whitted.json
	@echo "image: $(CURDIR)/out/whitted.png"

test: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

test-sanitize: deps
	@cmake -S . -B build-sanitize -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DROWTRACE_SANITIZE=ON >/dev/null
	@cmake --build build-sanitize -j $(JOBS)
	@cd build-sanitize && ASAN_OPTIONS=detect_leaks=0 ctest --output-on-failure -j $(JOBS)

bench: build
	@scripts/install-deps.sh bench
	@bench/run-benchmarks.sh $(BUILD)

clean:
	rm -rf $(BUILD) build-sanitize
