# The two commands of the README:
#   make demo   install missing Debian packages, build, make the built-in data, train, evaluate
#   make test   install missing Debian packages, build, run every test
BUILD ?= build
JOBS ?= $(shell nproc)

.PHONY: setup build demo test bench clean

setup:
	bash scripts/setup.sh

build: setup
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release
	cmake --build $(BUILD) -j $(JOBS)

demo: build
	bash scripts/demo.sh $(BUILD)

test: build
	ctest --test-dir $(BUILD) -j $(JOBS) --output-on-failure

bench: build
	bash scripts/bench.sh $(BUILD)

clean:
	rm -rf $(BUILD)
