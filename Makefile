# The README's two commands: `make demo` and `make test`. Both install what is missing and
# configure Release in build/; `make demo` builds only the duet executable (and the libraries it
# links) and runs the demo, `make test` builds everything (tests, benchmarks) and runs the suite.
BUILD      ?= build
JOBS       ?= $(shell nproc)
DUET_DATA  ?= $(abspath ../shared/data)
export DUET_DATA

.PHONY: all deps configure build build-duet test demo bench format clean

all: build

deps:
	@scripts/install-deps.sh

$(BUILD)/CMakeCache.txt: | deps
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release

configure: $(BUILD)/CMakeCache.txt

build: deps configure
	cmake --build $(BUILD) -j $(JOBS)

build-duet: deps configure
	cmake --build $(BUILD) -j $(JOBS) --target duet

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)

demo: build-duet
	@scripts/ensure-data.sh
	$(BUILD)/duet demo

bench: build
	@for b in $(BUILD)/bench/*_benchmark; do echo "== $$b"; $$b; done

format:
	clang-format -i $$(git ls-files '*.hpp' '*.cpp')

clean:
	rm -rf $(BUILD) build-asan
