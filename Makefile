# Thin wrapper over CMake. `make demo` and `make test` install missing Debian packages first.
BUILD ?= build
WERROR ?= OFF
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: deps configure build demo test test-asan test-ubsan test-tsan fuzz clean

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

# Sanitized builds keep -O2 -g (RelWithDebInfo): at -O0 Eigen is ~50x slower and the lockstep
# scenario runs would take an hour; the reports still carry file:line.
test-asan:
	@$(MAKE) test BUILD=build-asan CMAKE_FLAGS="-DSTICKSLIP_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo"

test-ubsan:
	@$(MAKE) test BUILD=build-ubsan CMAKE_FLAGS="-DSTICKSLIP_UBSAN=ON"

test-tsan:
	@$(MAKE) test BUILD=build-tsan CMAKE_FLAGS="-DSTICKSLIP_TSAN=ON"

# Long fuzzing run (clang-14, build-fuzz/): every target for FUZZ_SECONDS, FUZZ_JOBS at a time.
# New corpus entries stay in build-fuzz/corpus-<target> (docs/reliability.md, "Fuzzing").
FUZZ_SECONDS ?= 600
FUZZ_JOBS ?= 2
fuzz:
	@bash tests/fuzz/run_fuzz.sh --seconds $(FUZZ_SECONDS) --jobs $(FUZZ_JOBS) $(FUZZ_TARGETS)

clean:
	rm -rf build build-asan build-ubsan build-tsan
