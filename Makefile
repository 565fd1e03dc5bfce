# Thin entry point. `make test` is the README's (and CI's) test command.
BUILD_DIR ?= build
JOBS ?= $(shell nproc)

.PHONY: deps build test asan format clean npm

deps:
	@scripts/install-deps

npm: deps
	@scripts/install-npm

build: deps
	@cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=Release >/dev/null
	@cmake --build $(BUILD_DIR) -j $(JOBS)

test: build npm
	@cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

asan: deps npm
	@cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Asan -DNONOBTUSE_BUILD_BENCH=OFF >/dev/null
	@cmake --build build-asan -j $(JOBS)
	@cd build-asan && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 ctest --output-on-failure -j $(JOBS)

format:
	@git ls-files '*.cpp' '*.h' | xargs clang-format -i

clean:
	rm -rf $(BUILD_DIR) build-asan
