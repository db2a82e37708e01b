# The two commands of the README:
#   make demo   install missing Debian packages, build the command, make the built-in data, train, evaluate
#   make test   install missing Debian packages, build everything, run every test
BUILD ?= build
JOBS ?= $(shell nproc)

.PHONY: setup configure build demo test bench clean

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

test: build
	ctest --test-dir $(BUILD) -j $(JOBS) --output-on-failure

bench: build
	bash scripts/bench.sh $(BUILD)

clean:
	rm -rf $(BUILD)
