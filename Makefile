# Thin entry point. `make test` is the README's (and CI's) test command.
BUILD_DIR ?= build
JOBS ?= $(shell nproc)

.PHONY: deps build test asan format clean npm fuzz

deps:
	@scripts/install-deps

npm: deps
	@scripts/install-npm

# npm first: the build bundles web/ (the page at /) from web/node_modules.
build: deps npm
	@cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=Release >/dev/null
	@cmake --build $(BUILD_DIR) -j $(JOBS)

# The upload fuzzer (clang, libFuzzer) runs first for a bounded 60 s, so that
# the main suite's ctest summary is what the run ends with.
test: build fuzz
	@cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

FUZZ_DIR ?= build-fuzz
fuzz: deps npm
	@cmake -S . -B $(FUZZ_DIR) -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Release \
	  -DNONOBTUSE_BUILD_FUZZERS=ON -DNONOBTUSE_BUILD_BENCH=OFF >/dev/null
	@cmake --build $(FUZZ_DIR) -j $(JOBS) --target fuzz_upload
	@cd $(FUZZ_DIR) && ctest --output-on-failure -R fuzz_upload

asan: deps npm
	@cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Asan -DNONOBTUSE_BUILD_BENCH=OFF >/dev/null
	@cmake --build build-asan -j $(JOBS)
	@cd build-asan && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 ctest --output-on-failure -j $(JOBS)

format:
	@git ls-files '*.cpp' '*.h' | xargs clang-format -i

clean:
	rm -rf $(BUILD_DIR) build-asan build-fuzz build-bench

# The service with its embedded defaults (README's first command). Ctrl-C drains and stops it.
.PHONY: serve
serve: build
	@echo "nonobtuse-server: http://127.0.0.1:8080  (contract: http://127.0.0.1:8080/v1/openapi.yaml)"
	@exec $(BUILD_DIR)/bin/nonobtuse-server --host 127.0.0.1 --port 8080

# Our methods against CGAL 5.5's isotropic_remeshing on ../shared/meshes
# (bench/bench_remesh.cpp), in its own Release build dir with CGAL enabled.
# Options: make bench BENCH_ARGS="--repeat 3", "--scale 0.5 --mesh spot", "--scaling", "--big"
# (the whole job on a 2.2M-face upload and a scan-like copy beside CGAL, issue 22).
BENCH_DIR ?= build-bench
BENCH_ARGS ?=
.PHONY: bench
bench: deps npm
	@cmake -S . -B $(BENCH_DIR) -DCMAKE_BUILD_TYPE=Release -DNONOBTUSE_BUILD_CGAL_BENCH=ON -DNONOBTUSE_BUILD_TESTS=OFF >/dev/null
	@cmake --build $(BENCH_DIR) -j $(JOBS) --target bench_remesh >&2
	@$(BENCH_DIR)/bin/bench_remesh $(BENCH_ARGS)
