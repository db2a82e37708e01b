# The two commands of the README:
#   make demo   install missing Debian packages, build the command, make the built-in data, train, evaluate
#   make test   install missing Debian packages, build everything, run every test; then build the
#               test suite again with AddressSanitizer + UndefinedBehaviorSanitizer and run it
# More (docs/reliability.md):
#   make test-normal   the normal suite only (build/)
#   make test-asan     the suite under ASan + UBSan (build-asan/)
#   make test-tsan     the threaded tests under ThreadSanitizer (build-tsan/, against a oneTBB built
#                      with TSan into build-tsan/tbb/ by scripts/tsan-tbb.sh; not part of `make test`)
#   scripts/fuzz.sh TARGET SECONDS   fuzz one parser (build-fuzz/, Clang)
BUILD ?= build
ASAN_BUILD ?= build-asan
TSAN_BUILD ?= build-tsan
JOBS ?= $(shell nproc)
# The sanitizer builds: the library, the command and the test programs, at -O1 with assertions
# on; without the benchmarks, the Python module (an interpreter would have to load the
# sanitizer runtime first), the instruction-set variant libraries and the install test (both
# check results and packaging, not memory; the dispatched hot loops run in every other test).
SANITIZED = -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
            -DIRONBAG_BUILD_BENCH=OFF -DIRONBAG_BUILD_PYTHON=OFF
# The tests that run threads: training (TBB), classification with a shared model, scenes, data
# sets; the TSan build builds only these (and the command test_sim_dataset runs). Not part of
# `make test`: oneTBB's build, the TSan build and the run take about 25 minutes on 2 cores.
TSAN_TARGETS = test_threads test_classify test_end_to_end test_segment test_model_file test_sim_dataset
TSAN_TESTS = $(subst $(eval) ,|,$(strip $(TSAN_TARGETS)))
# Debian's libtbb is not built with TSan, which then cannot see TBB's synchronisation: the TSan
# build links a oneTBB of Debian's version built with TSan (scripts/tsan-tbb.sh, once per build
# folder; its imported target's RUNPATH makes the programs load it). tests/tsan.supp covers the
# libraries that stay uninstrumented (glibc's tzset, assimp, Embree).
TSAN_TBB = $(abspath $(TSAN_BUILD))/tbb

.PHONY: setup configure build demo test test-normal test-asan test-tsan bench clean

setup:
	bash scripts/setup.sh

configure: setup
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release

build: configure
	cmake --build $(BUILD) -j $(JOBS)

# The demo runs the command only, so it builds the command only (not the tests and benchmarks).
demo: configure
	cmake --build $(BUILD) -j $(JOBS) --target ironbag_cli
	bash scripts/demo.sh $(BUILD)

test: test-normal test-asan

test-normal: build
	ctest --test-dir $(BUILD) -j $(JOBS) --output-on-failure

test-asan: setup
	cmake -S . -B $(ASAN_BUILD) $(SANITIZED) -DIRONBAG_SANITIZE=address,undefined
	cmake --build $(ASAN_BUILD) -j $(JOBS)
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=1 \
	LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp:print_suppressions=0 \
	UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest --test-dir $(ASAN_BUILD) -j $(JOBS) --output-on-failure

$(TSAN_TBB)/tsan-tbb.stamp: | setup
	JOBS=$(JOBS) bash scripts/tsan-tbb.sh $(TSAN_TBB)

test-tsan: setup $(TSAN_TBB)/tsan-tbb.stamp
	cmake -S . -B $(TSAN_BUILD) $(SANITIZED) -DIRONBAG_SANITIZE=thread -DTBB_DIR=$(TSAN_TBB)/lib/cmake/TBB
	cmake --build $(TSAN_BUILD) -j $(JOBS) --target $(TSAN_TARGETS)
	TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1:suppressions=$(CURDIR)/tests/tsan.supp \
	  ctest --test-dir $(TSAN_BUILD) -j $(JOBS) --output-on-failure -R '^($(TSAN_TESTS))$$'

bench: build
	bash scripts/bench.sh $(BUILD)

clean:
	rm -rf $(BUILD) $(ASAN_BUILD) $(TSAN_BUILD)
