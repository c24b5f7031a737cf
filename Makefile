# Thin wrapper around CMake. `make demo` and `make test` install the Debian
# packages they need (as root, through apt-get) when they are missing.
BUILD ?= build
JOBS  ?= $(shell nproc)

DEBIAN_PACKAGES = cmake g++ make libeigen3-dev libyaml-cpp-dev nlohmann-json3-dev \
                  libcli11-dev libfmt-dev libnanoflann-dev libgtest-dev libgmock-dev \
                  libbenchmark-dev chromium python3-pil \
                  libmujoco-dev libqhull-dev libgl-dev \
                  libompl-dev libboost-serialization-dev libboost-filesystem-dev libboost-system-dev

.PHONY: deps configure build demo test test-minimal bench clean

deps:
	@./scripts/install-deps.sh $(DEBIAN_PACKAGES)

configure: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release

build: configure
	cmake --build $(BUILD) -j $(JOBS)

demo: build
	./scripts/demo.sh $(BUILD)

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# The library without its optional parts (OMPL, MuJoCo): it still plans,
# checks and renders, and its tests pass.
test-minimal: deps
	cmake -S . -B $(BUILD)-minimal -DCMAKE_BUILD_TYPE=Release -DKINOATLAS_WITH_OMPL=OFF \
	      -DKINOATLAS_WITH_MUJOCO=OFF -DKINOATLAS_BUILD_BENCH=OFF
	cmake --build $(BUILD)-minimal -j $(JOBS)
	cd $(BUILD)-minimal && ctest --output-on-failure -j $(JOBS)

bench: build
	$(BUILD)/bench/bench_kernels

clean:
	rm -rf $(BUILD) $(BUILD)-minimal
