# The two set-up commands of the README. Both bootstrap (Debian packages via apt-get,
# only what is missing), configure and build with -j2 (the machine has 2 cores).
BUILD ?= build
JOBS ?= 2
OUT ?= out/quickstart
CMAKE_FLAGS ?=

# cmake --build runs make below this one: keep its log free of Entering/Leaving lines.
MAKEFLAGS += --no-print-directory

.PHONY: run test test-release test-sanitize test-sanitize-all test-fuzz sanitize-configure build bootstrap configure bench clean

bootstrap:
	@scripts/bootstrap

configure: bootstrap
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS) > $(BUILD).configure.log 2>&1 || (cat $(BUILD).configure.log; exit 1)

build: configure
	@cmake --build $(BUILD) -j$(JOBS)

# Build only the executable (and the libraries it links), then run the default scenario
# with scoring and figures; the tests and benchmarks are built by `make test`.
run: configure
	@cmake --build $(BUILD) -j$(JOBS) --target roughscan
	@$(BUILD)/app/roughscan run scenarios/quickstart.yaml --out $(OUT)

# `make test` is what CI runs (.ci/run): three stages, one after the other, each printing
# the wall time of its build and of its tests. tests/known_failing.txt lists tests left out
# until fixed.
#   test-release   the Release build and every test (ctest)
#   test-sanitize  the clang ASan + UBSan build (build-sanitize/) of the `sanitize` build
#                  preset in CMakePresets.json, and those tests
#   test-fuzz      the five libFuzzer targets (same build): a short run of each (FUZZ_SECONDS)
#                  and their regression inputs, then each fuzzer's executions
KNOWN_FAILING := $(shell grep -v '^\#' tests/known_failing.txt | grep . | paste -sd'|')
SAN_BUILD := build-sanitize
# 16 s for each of the five fuzzers: the 80 s of fuzzing the stage had with four at 20 s.
FUZZ_SECONDS ?= 16
# The simulator cases the sanitize subset leaves to test-sanitize-all (seconds each under
# ASan; its render of each class, SimulatorTest.ThreeFramesOfEachClassRender, stays).
SAN_SLOW := ^SimulatorTest\.(Occlusion|StripeContrast|BandPass|ImagesDoNotDepend|HorizontalSurvey|SpeckleNoise|RollingShutter)
# $(call timed,WHAT,COMMANDS): runs COMMANDS, then prints "make WHAT: N s".
timed = @t0=$$(date +%s); $(2) && echo "make $(1): $$(( $$(date +%s) - t0 )) s"

# The stages run in this order even under `make -j` (their builds use JOBS cores each).
.NOTPARALLEL:
test: test-release test-sanitize test-fuzz

test-release: configure
	$(call timed,test-release build,cmake --build $(BUILD) -j$(JOBS))
	$(call timed,test-release ctest,cd $(BUILD) && ctest --output-on-failure -j$(JOBS) --timeout 600 $(if $(KNOWN_FAILING),-E '$(KNOWN_FAILING)'))

sanitize-configure: bootstrap
	@cmake --preset sanitize -DROUGHSCAN_FUZZ_SECONDS=$(FUZZ_SECONDS) > $(SAN_BUILD).configure.log 2>&1 || (cat $(SAN_BUILD).configure.log; exit 1)

# -E on the command line replaces the preset's exclusions, so they are repeated here.
test-sanitize: sanitize-configure
	$(call timed,test-sanitize build,cmake --build --preset sanitize -j$(JOBS))
	$(call timed,test-sanitize ctest,ctest --preset sanitize -E '_NOT_BUILT$$|^InstallTest|^FuzzTest\.|$(SAN_SLOW)$(if $(KNOWN_FAILING),|$(KNOWN_FAILING))')

# Everything under the sanitizers (not part of `make test`; long): the whole build and
# every test, the slow simulator cases and the end-to-end suites included.
test-sanitize-all: sanitize-configure
	$(call timed,test-sanitize-all build,cmake --build --preset sanitize-all -j$(JOBS))
	$(call timed,test-sanitize-all ctest,ctest --preset sanitize-all -E '_NOT_BUILT$$|^InstallTest|^FuzzTest\.$(if $(KNOWN_FAILING),|$(KNOWN_FAILING))')

test-fuzz: sanitize-configure
	$(call timed,test-fuzz build,cmake --build --preset fuzz -j$(JOBS))
	$(call timed,test-fuzz ctest,ctest --preset fuzz)
	@fuzz/summary $(SAN_BUILD)/Testing/Temporary/LastTest.log

bench: build
	@for b in $(BUILD)/bench/*_benchmark; do $$b; done

clean:
	@rm -rf $(BUILD) $(BUILD).configure.log $(SAN_BUILD) $(SAN_BUILD).configure.log
