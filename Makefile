# Entry points for people: `make demo` sets up, builds and runs the benchmark table on the
# built-in animations; `make test` sets up, builds and runs every test.
BUILD ?= build
TSAN_BUILD ?= build-tsan
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release -DBIHRT_NATIVE=ON

.PHONY: setup configure build demo test tsan clean

setup:
	@bash scripts/setup.sh

configure: setup
	@cmake -S . -B $(BUILD) $(CMAKE_FLAGS) > /dev/null

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

demo: build
	$(BUILD)/bin/bihrt bench --quick

# The tests of many threads at once (the lazy tree, auto's cost tally) also run under
# ThreadSanitizer, in a build of their own.
tsan: setup
	@cmake -S . -B $(TSAN_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBIHRT_SANITIZE=thread \
	  -DBIHRT_BUILD_APPS=OFF -DBIHRT_BUILD_BENCH=OFF -DBIHRT_WITH_EMBREE=OFF > /dev/null
	@cmake --build $(TSAN_BUILD) -j $(JOBS) --target lazy_threads_test auto_strategy_test
	TSAN_OPTIONS="halt_on_error=1 suppressions=tests/tsan.supp" $(TSAN_BUILD)/bin/lazy_threads_test
	TSAN_OPTIONS="halt_on_error=1 suppressions=tests/tsan.supp" $(TSAN_BUILD)/bin/auto_strategy_test \
	  --gtest_filter=AutoStrategy.CountsEveryRayWhenManyThreadsTraceAtOnce

test: build tsan
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)

clean:
	rm -rf $(BUILD) $(TSAN_BUILD)
