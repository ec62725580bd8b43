# Entry points for people: `make demo` sets up, builds and runs the benchmark table on the
# built-in animations; `make test` sets up, builds and runs every test.
BUILD ?= build
TSAN_BUILD ?= build-tsan
ASAN_BUILD ?= build-asan
FUZZ_BUILD ?= build-fuzz
# How long `make fuzz` (and so `make test`) runs each fuzz target; shorten it for a quick check.
FUZZ_SECONDS ?= 60
# The sanitizer and fuzzer builds use clang: libFuzzer needs it, and it compiles the sanitized
# tests in a third of GCC's time.
CLANG_CXX ?= clang++-14
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release -DBIHRT_NATIVE=ON

.PHONY: setup configure build demo test tsan asan fuzz clean

setup:
	@bash scripts/setup.sh

configure: setup
	@cmake -S . -B $(BUILD) $(CMAKE_FLAGS) > /dev/null

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

demo: build
	$(BUILD)/bin/bihrt bench --quick

# The tests of many threads at once (the lazy tree, auto's cost tally) also run under
# ThreadSanitizer, in a build of their own (without MPI, as asan below).
tsan: setup
	@cmake -S . -B $(TSAN_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBIHRT_SANITIZE=thread \
	  -DBIHRT_BUILD_APPS=OFF -DBIHRT_BUILD_BENCH=OFF -DBIHRT_WITH_EMBREE=OFF \
	  -DBIHRT_WITH_MPI=OFF > /dev/null
	@cmake --build $(TSAN_BUILD) -j $(JOBS) --target lazy_threads_test auto_strategy_test
	TSAN_OPTIONS="halt_on_error=1 suppressions=tests/tsan.supp" $(TSAN_BUILD)/bin/lazy_threads_test
	TSAN_OPTIONS="halt_on_error=1 suppressions=tests/tsan.supp" $(TSAN_BUILD)/bin/auto_strategy_test \
	  --gtest_filter=AutoStrategy.CountsEveryRayWhenManyThreadsTraceAtOnce

# Every test again under AddressSanitizer and UndefinedBehaviorSanitizer, in a build of their
# own; the first report fails the test (-fno-sanitize-recover, halt_on_error). Without the
# viewer's window: at exit LeakSanitizer reports what libdbus and the X libraries SDL loads
# keep (1 KB in 3 blocks), and once SDL_Quit has unloaded those libraries no suppression can
# name them; the view tests then check the command's no-viewer error instead.
# Without MPI too: its libraries are not instrumented, so the sanitizers would see only our
# half of each exchange; the MPI tests then check that a build without MPI refuses to run as
# one of several ranks.
asan: setup
	@cmake -S . -B $(ASAN_BUILD) -DCMAKE_CXX_COMPILER=$(CLANG_CXX) -DCMAKE_BUILD_TYPE=Release \
	  -DBIHRT_SANITIZE=address,undefined -DBIHRT_BUILD_BENCH=OFF -DBIHRT_WITH_EMBREE=OFF \
	  -DBIHRT_WITH_VIEWER=OFF -DBIHRT_WITH_MPI=OFF > /dev/null
	@cmake --build $(ASAN_BUILD) -j $(JOBS)
	ASAN_OPTIONS="halt_on_error=1 detect_stack_use_after_return=1" \
	  UBSAN_OPTIONS="halt_on_error=1 print_stacktrace=1" \
	  ctest --test-dir $(ASAN_BUILD) --output-on-failure -j $(JOBS) -E '$(ASAN_EXCLUDE)'
# Sanitized code runs 4-5x slower (BuiltinStrategies on this shared machine: the doll 76 s
# against 15 plain, the hand 161 s against 39), so these are left to the plain run above: the
# hand, Ben and the fairy against brute force (39, 199 and 352 s plain, some 3, 15 and 25 min
# sanitized) and `bench --quick` end to end (25-55 s plain, over 270 s sanitized by GCC). The
# same code runs sanitized on the doll and on the small scenes of the other strategy tests, and
# the bench runner in the BenchRunner tests; the whole make test stays near 25 minutes.
# (ctest names a parameterised case "Suite.Test/param  # GetParam() = ...", hence no $.)
ASAN_EXCLUDE ?= BuiltinStrategies\..*/(hand|ben|fairy) |BenchCli\.QuickRunsEveryRow

# Each libFuzzer target in fuzz/ for FUZZ_SECONDS, from its seed corpus in fuzz/corpus/NAME/
# (and its dictionary fuzz/NAME.dict, if any).
# What a run adds to the corpus stays in $(FUZZ_BUILD)/corpus/NAME; an input that fails is
# written to $(FUZZ_BUILD)/artifacts/ and fails the run.
FUZZ_TARGETS = obj ray_file gltf md2
fuzz: setup
	@cmake -S . -B $(FUZZ_BUILD) -DCMAKE_CXX_COMPILER=$(CLANG_CXX) -DCMAKE_BUILD_TYPE=Release \
	  -DBIHRT_BUILD_FUZZERS=ON -DBIHRT_SANITIZE=address,undefined -DBIHRT_BUILD_TESTS=OFF \
	  -DBIHRT_BUILD_APPS=OFF -DBIHRT_BUILD_BENCH=OFF -DBIHRT_WITH_EMBREE=OFF > /dev/null
	@cmake --build $(FUZZ_BUILD) -j $(JOBS) $(FUZZ_TARGETS:%=--target %_fuzzer)
	@mkdir -p $(FUZZ_BUILD)/artifacts
	@set -e; for t in $(FUZZ_TARGETS); do \
	  mkdir -p $(FUZZ_BUILD)/corpus/$$t; \
	  echo "fuzz: $$t for $(FUZZ_SECONDS) s"; \
	  dict=; if [ -f fuzz/$$t.dict ]; then dict=-dict=fuzz/$$t.dict; fi; \
	  $(FUZZ_BUILD)/bin/$${t}_fuzzer -max_total_time=$(FUZZ_SECONDS) -timeout=10 -rss_limit_mb=2048 \
	    $$dict -print_final_stats=1 -artifact_prefix=$(FUZZ_BUILD)/artifacts/$${t}- \
	    $(FUZZ_BUILD)/corpus/$$t fuzz/corpus/$$t 2> $(FUZZ_BUILD)/$$t.log \
	    || { tail -n 60 $(FUZZ_BUILD)/$$t.log; exit 1; }; \
	  grep -E '^stat::number_of_executed_units|^#[0-9]+ *DONE' $(FUZZ_BUILD)/$$t.log || true; \
	done

test: build tsan
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)
	@$(MAKE) --no-print-directory asan fuzz

clean:
	rm -rf $(BUILD) $(TSAN_BUILD) $(ASAN_BUILD) $(FUZZ_BUILD)
