# Thin wrapper over CMake. `make demo` and `make test` install missing Debian packages first.
BUILD ?= build
WERROR ?= OFF
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: deps configure build demo test test-asan test-tsan fuzz clean

deps:
	@bash tools/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD) -DSTICKSLIP_WERROR=$(WERROR) $(CMAKE_FLAGS) >/dev/null

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

demo: build
	@bash tools/demo.sh $(BUILD)

test: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS) --timeout 900

test-asan:
	@$(MAKE) test BUILD=build-asan CMAKE_FLAGS="-DSTICKSLIP_SANITIZE=ON -DCMAKE_BUILD_TYPE=Debug"

test-tsan:
	@$(MAKE) test BUILD=build-tsan CMAKE_FLAGS="-DSTICKSLIP_TSAN=ON"

clean:
	rm -rf build build-asan build-tsan
