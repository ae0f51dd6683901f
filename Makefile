# The README's two commands: `make demo` runs the main job on the embedded facility, `make test` runs
# the tests. Both install missing Debian packages first, then configure and build (Release, -j2).
BUILD ?= build
JOBS ?= 2
CMAKE_FLAGS ?=

.PHONY: all deps configure build demo test test-long bench clean

all: build

deps:
	@bash scripts/install-deps

configure: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS) >/dev/null

build: configure
	@cmake --build $(BUILD) -j$(JOBS)

demo: build
	@bash scripts/demo $(BUILD)

# the default suite; long studies carry the CTest label "long" and run with `make test-long`
test: build
	@cd $(BUILD) && ctest --output-on-failure -j$(JOBS) -LE long

test-long: build
	@cd $(BUILD) && ctest --output-on-failure -j$(JOBS) -L long

bench: build
	@cmake --build $(BUILD) -j$(JOBS) --target aplnav_bench
	@$(BUILD)/bench/aplnav_bench --benchmark_counters_tabular=true

clean:
	@rm -rf $(BUILD)
