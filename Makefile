# The README's two commands: `make demo` and `make test`. Both set everything up first.
BUILD ?= build
JOBS ?= $(shell nproc)
PRESET ?= release
MVTF := $(BUILD)/bin/mvtf

.PHONY: setup build demo test bench fuzz data clean

setup:
	@bash scripts/bootstrap

build: setup
	cmake --preset $(PRESET) -DCMAKE_BUILD_TYPE=Release >/dev/null
	cmake --build $(BUILD) -j $(JOBS)

data: build
	@bash scripts/fetch-data

demo: build
	@bash scripts/demo

test: build data
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS) --timeout 900

bench: build
	@bash scripts/bootstrap bench
	@bash scripts/bench

# make test runs each fuzz target for 20 s; this for FUZZ_SECONDS each (default 300).
FUZZ_SECONDS ?= 300
fuzz: setup
	cmake --preset fuzz >/dev/null
	cmake --build build-fuzz -j $(JOBS)
	@bash scripts/fuzz build-fuzz $(FUZZ_SECONDS)

clean:
	rm -rf $(BUILD) build-fuzz build-asan
