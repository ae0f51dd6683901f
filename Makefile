# The README's two commands: `make demo` runs the main job on the embedded facility, `make test` runs
# the tests. Both install missing Debian packages first, then configure and build (Release, -j2).
BUILD ?= build
JOBS ?= 2
CMAKE_FLAGS ?=

.PHONY: all deps configure build demo test test-long bench clean test-asan fuzz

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
	@rm -rf $(BUILD) $(SAN_BUILD)

# `make test-asan` and `make fuzz` share one sanitizer build (clang, ASan+UBSan, -O1, assertions on, libFuzzer
# coverage hooks) in $(SAN_BUILD); neither is in CI (.ci/run stays `make test`). See README "Fuzzing and sanitizers".
SAN_BUILD ?= build-san
SAN_CONFIGURE = cmake -S . -B $(SAN_BUILD) -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Sanitize \
  -DCMAKE_CXX_FLAGS_SANITIZE="-O1 -gline-tables-only" -DAPLNAV_SANITIZE=ON -DAPLNAV_FUZZ=ON $(CMAKE_FLAGS) >/dev/null
# third-party leaks are suppressed in fuzz/lsan.supp (a reason each); our own are fixed
SAN_ENV = ASAN_OPTIONS=detect_leaks=1:detect_stack_use_after_return=1:check_initialization_order=1 \
  LSAN_OPTIONS=suppressions=$(CURDIR)/fuzz/lsan.supp:print_suppressions=0 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# the Slurm test drives a cluster in containers and the install tests build packages: neither is about
# memory errors in aplnav, and both take minutes more under ASan
ASAN_EXCLUDE ?= ^(slurm/|install/)
test-asan: deps
	@$(SAN_CONFIGURE)
	@ASAN_OPTIONS=detect_leaks=0 cmake --build $(SAN_BUILD) -j$(JOBS)
	@cd $(SAN_BUILD) && $(SAN_ENV) ctest --output-on-failure -j$(JOBS) -LE long -E '$(ASAN_EXCLUDE)'

# `make fuzz`: each harness of fuzz/ for FUZZ_SECONDS, starting from its committed corpus fuzz/corpus/<target>/
# (what it adds goes to $(SAN_BUILD)/corpus/<target>/, crashing inputs to $(SAN_BUILD)/crashes/)
FUZZ_SECONDS ?= 60
FUZZ_TARGETS ?= map_yaml world_yaml rules_yaml image teleop_script session_log study_api
FUZZ_FLAGS ?= -rss_limit_mb=2048 -malloc_limit_mb=2048 -timeout=10 -max_len=65536
fuzz: deps
	@$(SAN_CONFIGURE)
	@ASAN_OPTIONS=detect_leaks=0 cmake --build $(SAN_BUILD) -j$(JOBS) --target $(addprefix fuzz_,$(FUZZ_TARGETS))
	@mkdir -p $(SAN_BUILD)/crashes
	@set -e; for t in $(FUZZ_TARGETS); do \
	  mkdir -p $(SAN_BUILD)/corpus/$$t; \
	  echo "== fuzz_$$t for $(FUZZ_SECONDS) s"; \
	  $(SAN_ENV) $(SAN_BUILD)/fuzz/fuzz_$$t $(FUZZ_FLAGS) -max_total_time=$(FUZZ_SECONDS) -print_final_stats=1 \
	    -artifact_prefix=$(SAN_BUILD)/crashes/$$t- $(SAN_BUILD)/corpus/$$t fuzz/corpus/$$t; \
	done
