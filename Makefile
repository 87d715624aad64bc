# The README's two commands: `make demo` and `make test`. Both install what is missing,
# configure and build Release in build/, then run the demo or the whole test suite.
BUILD      ?= build
JOBS       ?= $(shell nproc)
DUET_DATA  ?= $(abspath ../shared/data)
export DUET_DATA

.PHONY: all deps configure build test demo bench format clean

all: build

deps:
	@scripts/install-deps.sh

$(BUILD)/CMakeCache.txt: | deps
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release

configure: $(BUILD)/CMakeCache.txt

build: deps configure
	cmake --build $(BUILD) -j $(JOBS)

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)

demo: build
	@scripts/ensure-data.sh
	$(BUILD)/duet demo

bench: build
	@for b in $(BUILD)/bench/*_benchmark; do echo "== $$b"; $$b; done

format:
	clang-format -i $$(git ls-files '*.hpp' '*.cpp')

clean:
	rm -rf $(BUILD) build-asan
