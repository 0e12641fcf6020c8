# boms: the two commands that matter are `make run` and `make test`.
BUILD    ?= build
JOBS     ?= $(shell nproc)
CMAKE_FLAGS ?= -DBOMS_WERROR=ON
BOMS     := $(BUILD)/bin/boms

.PHONY: all deps configure build run test bench python test-sanitize fuzz clean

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

# The Python module boms_select, installed for /usr/bin/python3 (user site-packages).
python: build
	@test -n "$$(ls $(BUILD)/python/boms_select*.so 2>/dev/null)" \
	  || { echo "boms_select was not built: install pybind11-dev and python3-dev (scripts/install-deps.sh)"; exit 1; }
	@site=$$(/usr/bin/python3 -m site --user-site) && mkdir -p "$$site" && cp $(BUILD)/python/boms_select*.so "$$site/" \
	  && echo "installed boms_select into $$site" && cd / && /usr/bin/python3 -c "import boms_select"

bench: build
	$(BUILD)/bench/bench_select
	$(BUILD)/bench/bench_envs
	$(BUILD)/bench/bench_sac
	$(BUILD)/bench/bench_stacked
	PYTHONPATH=$(BUILD)/python OPENBLAS_NUM_THREADS=1 /usr/bin/python3 bench/python_select.py
	/usr/bin/python3 bench/select_process.py $(BUILD)/bin
	/usr/bin/python3 bench/sac_reference.py --threads 1
	MALLOC_MMAP_THRESHOLD_=268435456 MALLOC_TRIM_THRESHOLD_=536870912 /usr/bin/python3 bench/sac_reference.py --threads 1 --flush-denormal
	$(BUILD)/bench/bench_dynamics
	/usr/bin/python3 bench/ensemble_reference.py --threads 1
	MALLOC_MMAP_THRESHOLD_=268435456 MALLOC_TRIM_THRESHOLD_=536870912 /usr/bin/python3 bench/ensemble_reference.py --threads 1 --flush-denormal

test-sanitize:
	$(MAKE) test BUILD=build-sanitize CMAKE_FLAGS="-DBOMS_SANITIZE=ON -DBOMS_BUILD_BENCH=OFF"

# libFuzzer (clang) on the readers of user input: journal, manifest, config,
# distance file. Each runs FUZZ_SECONDS on a copy of its committed seed corpus
# (fuzz/corpus/TARGET); crashes land in build-fuzz/crashes/ and fail the target.
FUZZ_SECONDS ?= 60
FUZZ_TARGETS := journal manifest config distances
fuzz:
	@./scripts/install-deps.sh --fuzz
	@CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBOMS_FUZZ=ON \
	  > build-fuzz.configure.log 2>&1 || { cat build-fuzz.configure.log; exit 1; }
	@cmake --build build-fuzz -j $(JOBS)
	@mkdir -p build-fuzz/crashes
	@for t in $(FUZZ_TARGETS); do \
	  rm -rf build-fuzz/work/$$t && mkdir -p build-fuzz/work/$$t && cp fuzz/corpus/$$t/* build-fuzz/work/$$t/; \
	  echo "fuzz_$$t: $(FUZZ_SECONDS) s"; \
	  build-fuzz/fuzz/fuzz_$$t build-fuzz/work/$$t -max_total_time=$(FUZZ_SECONDS) -max_len=8192 \
	    -artifact_prefix=build-fuzz/crashes/$$t- -print_final_stats=1 2> build-fuzz/fuzz_$$t.log \
	    || { tail -40 build-fuzz/fuzz_$$t.log; exit 1; }; \
	  grep -E "stat::number_of_executed_units|cov:" build-fuzz/fuzz_$$t.log | tail -2; \
	done

clean:
	rm -rf $(BUILD) build-sanitize build-fuzz *.configure.log
