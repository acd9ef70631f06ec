# The two set-up commands of the README. Both bootstrap (Debian packages via apt-get,
# only what is missing), configure and build with -j2 (the machine has 2 cores).
BUILD ?= build
JOBS ?= 2
OUT ?= out/quickstart
CMAKE_FLAGS ?=

.PHONY: run test build bootstrap configure bench sanitize clean

bootstrap:
	@scripts/bootstrap

configure: bootstrap
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS) > $(BUILD).configure.log 2>&1 || (cat $(BUILD).configure.log; exit 1)

build: configure
	@cmake --build $(BUILD) -j$(JOBS)

# Build and run the default scenario with scoring and figures.
run: build
	@$(BUILD)/app/roughscan run scenarios/quickstart.yaml --out $(OUT)

# Build and pass the tests. tests/known_failing.txt lists tests left out until fixed.
KNOWN_FAILING := $(shell grep -v '^\#' tests/known_failing.txt | grep . | paste -sd'|')
test: build
	@cd $(BUILD) && ctest --output-on-failure -j$(JOBS) --timeout 600 $(if $(KNOWN_FAILING),-E '$(KNOWN_FAILING)')

bench: build
	@for b in $(BUILD)/bench/*_benchmark; do $$b; done

clean:
	@rm -rf $(BUILD) $(BUILD).configure.log
