# Thin wrapper around CMake. `make demo` and `make test` install the Debian
# packages they need (as root, through apt-get) when they are missing.
BUILD ?= build
JOBS  ?= $(shell nproc)

# Debian's interpreter, which has Debian's python3-numpy and python3-pytest
# (a pyenv shim first on PATH has not).
PYTHON ?= /usr/bin/python3

DEBIAN_PACKAGES = cmake g++ make libeigen3-dev libyaml-cpp-dev nlohmann-json3-dev \
                  libcli11-dev libfmt-dev libnanoflann-dev libgtest-dev libgmock-dev \
                  libbenchmark-dev doxygen clang-format chromium python3-pil libjs-three libfcl-dev libqhull-dev libsqlite3-dev parallel \
                  pybind11-dev python3-dev python3-numpy python3-pytest python3-mypy \
                  python3-venv python3-pip python3-setuptools python3-wheel python3-yaml python3-trajectory-msgs \
                  libmujoco-dev libgl-dev \
                  coinor-libipopt-dev pkg-config \
                  libompl-dev libboost-serialization-dev libboost-filesystem-dev libboost-system-dev

# The sanitizer build's compiler and runtimes.
SANITIZE_PACKAGES = clang libclang-rt-14-dev

.PHONY: deps configure build docs demo test test-minimal test-sanitize test-threads test-package bench clean

deps:
	@./scripts/install-deps.sh $(DEBIAN_PACKAGES)

configure: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DPython3_EXECUTABLE=$(PYTHON) -DKINOATLAS_REQUIRE_PYTHON_TESTS=ON

build: configure
	cmake --build $(BUILD) -j $(JOBS)

# The API reference from the public headers: build/docs/api/html/index.html.
docs: configure
	cmake --build $(BUILD) --target docs

demo: build
	./scripts/demo.sh $(BUILD)

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# The library without its optional parts (OMPL, MuJoCo, Ipopt): it still plans,
# checks and renders, and its tests pass.
test-minimal: deps
	cmake -S . -B $(BUILD)-minimal -DCMAKE_BUILD_TYPE=Release -DKINOATLAS_WITH_OMPL=OFF \
	      -DKINOATLAS_WITH_MUJOCO=OFF -DKINOATLAS_WITH_IPOPT=OFF -DKINOATLAS_BUILD_BENCH=OFF \
	      -DKINOATLAS_WITH_PYTHON=OFF
	cmake --build $(BUILD)-minimal -j $(JOBS)
	cd $(BUILD)-minimal && ctest --output-on-failure -j $(JOBS)

# The minimal configuration built with clang under AddressSanitizer and
# UBSan, with libFuzzer targets of the readers: the whole suite (but the
# installed-package test, whose outside project is not instrumented) and a
# short run of each fuzzer.
test-sanitize: deps
	@./scripts/install-deps.sh $(SANITIZE_PACKAGES)
	cmake -S . -B $(BUILD)-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
	      -DKINOATLAS_SANITIZE=ON -DKINOATLAS_FUZZ=ON -DKINOATLAS_WITH_OMPL=OFF -DKINOATLAS_WITH_MUJOCO=OFF \
	      -DKINOATLAS_WITH_IPOPT=OFF -DKINOATLAS_BUILD_BENCH=OFF -DKINOATLAS_FUZZ_CASES=150 -DKINOATLAS_FUZZ_BOUND=90
	cmake --build $(BUILD)-sanitize -j $(JOBS)
	cd $(BUILD)-sanitize && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1:abort_on_error=1 ctest --output-on-failure -j $(JOBS) -E consumer_project

# The threaded code under ThreadSanitizer (clang): the fork-join pair, the
# paired search and the race, the gap closer's columns on two threads, bench
# workers and a plan on four threads. Not part of `make test` (the build
# takes about 15 minutes on 2 cores).
THREAD_TESTS = ForkJoin.*:Threads.*:SearchRace.*:GapClosing.OnTwoThreads*:GapClosing.AStartTreeInTheGoalRegion*
test-threads: deps
	@./scripts/install-deps.sh $(SANITIZE_PACKAGES)
	cmake -S . -B $(BUILD)-tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ -DKINOATLAS_TSAN=ON \
	      -DKINOATLAS_WITH_OMPL=OFF -DKINOATLAS_WITH_MUJOCO=OFF -DKINOATLAS_WITH_IPOPT=OFF -DKINOATLAS_BUILD_BENCH=OFF \
	      -DKINOATLAS_WITH_PYTHON=OFF
	cmake --build $(BUILD)-tsan -j $(JOBS) --target test_fork_join test_planner test_gap_closing kinoatlas_cli
	for t in test_fork_join test_planner test_gap_closing; do \
	  TSAN_OPTIONS=halt_on_error=1 $(BUILD)-tsan/tests/$$t --gtest_filter='$(THREAD_TESTS)' || exit 1; done
	TSAN_OPTIONS=halt_on_error=1 $(BUILD)-tsan/kinoatlas bench problems/pendulum_swing_up.yaml --seeds 1-4 --jobs 2 \
	      --planners atlas-rrt --time-limit 60 >/dev/null
	TSAN_OPTIONS=halt_on_error=1 $(BUILD)-tsan/kinoatlas plan problems/five_bar_throw.yaml --threads 4 --seed 3 \
	      --out $(BUILD)-tsan/throw_4_threads.json

# pip install of the Python package from this tree, offline, into a fresh
# virtual environment (docs/PYTHON.md); it builds its own copy of the library.
test-package: deps
	./tests/package_test.sh . $(PYTHON)

bench: build
	$(BUILD)/bench/bench_kernels

clean:
	rm -rf $(BUILD) $(BUILD)-minimal $(BUILD)-sanitize $(BUILD)-tsan
