# boms: the two commands that matter are `make run` and `make test`.
BUILD    ?= build
JOBS     ?= $(shell nproc)
CMAKE_FLAGS ?=
BOMS     := $(BUILD)/bin/boms

.PHONY: all deps configure build run test bench test-sanitize clean

all: build

deps:
	@./scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS) > $(BUILD).configure.log 2>&1 \
	  || { cat $(BUILD).configure.log; exit 1; }

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

# The main job on its embedded default: BOMS on hopper-medium, quick profile (~5-10 min on 2 cores).
# --resume: a second `make run` continues (or just re-reports) runs/hopper-medium-quick-s0.
run: build
	$(BOMS) run --resume

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

bench: build
	$(BUILD)/bench/bench_select
	$(BUILD)/bench/bench_envs
	$(BUILD)/bench/bench_sac
	/usr/bin/python3 bench/sac_reference.py --threads 1
	MALLOC_MMAP_THRESHOLD_=268435456 MALLOC_TRIM_THRESHOLD_=536870912 /usr/bin/python3 bench/sac_reference.py --threads 1 --flush-denormal
	$(BUILD)/bench/bench_dynamics
	/usr/bin/python3 bench/ensemble_reference.py --threads 1
	MALLOC_MMAP_THRESHOLD_=268435456 MALLOC_TRIM_THRESHOLD_=536870912 /usr/bin/python3 bench/ensemble_reference.py --threads 1 --flush-denormal

test-sanitize:
	$(MAKE) test BUILD=build-sanitize CMAKE_FLAGS="-DBOMS_SANITIZE=ON -DBOMS_BUILD_BENCH=OFF"

clean:
	rm -rf $(BUILD) build-sanitize *.configure.log
