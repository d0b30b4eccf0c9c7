# The two commands of the README's quick start, as thin wrappers over the CMake presets.
#   make run   installs what is missing, builds, starts the server with the simulated arm and paints the
#              bundled sample (scripts/run-sample); the dashboard is at http://127.0.0.1:8080/
#   make test  installs what is missing, builds, and runs every test (release, then the unit and
#              integration tests under ASan + UBSan)
#   make fuzz  the libFuzzer targets: corpus replay plus FUZZ_SECONDS of fuzzing per target (not yet part of
#              `make test`: a complete green pass has not been seen)
#   make test-tsan  the server's unit + integration tests under ThreadSanitizer (not part of `make test`;
#              bench time: docs/reliability.md has its figures)
#   make run-offline  the same sample through `easel run` alone (no server, the 2D paint model)
#   make test-containers  only the container e2e (CTest label container, part of `make test`): the
#              images of docker/ built with podman on local Debian bases, the compose file run

SAMPLE := assets/samples/vase
OUT    ?= out/sample
JOBS   ?= $(shell nproc)
FUZZ_SECONDS ?= 20

.PHONY: deps build run run-offline test test-release test-containers test-sanitizers test-tsan fuzz format clean

# A fresh build folder has no CTest cost data, so ctest would start the tests in number order and
# leave the minute-long CLI and browser tests for last, on one core. Seed it with the committed
# costs (tests/ctest-costs/, refreshed by copying build/<preset>/Testing/Temporary/CTestCostData.txt);
# ctest keeps its own file up to date after that.
seed_costs = mkdir -p build/$(1)/Testing/Temporary && \
  { [ -f build/$(1)/Testing/Temporary/CTestCostData.txt ] || \
    cp tests/ctest-costs/$(1).txt build/$(1)/Testing/Temporary/CTestCostData.txt; }

deps:
	scripts/install-deps

build: deps
	cmake --preset release
	cmake --build --preset release -j $(JOBS)

run: build
	scripts/run-sample

run-offline: build
	./build/release/bin/easel run $(SAMPLE)/left.jpg $(SAMPLE)/right.jpg \
	  --background-left $(SAMPLE)/background_left.jpg --background-right $(SAMPLE)/background_right.jpg \
	  --calibration $(SAMPLE)/stereo.yml --out $(OUT) --force --no-resume

test-release: build
	$(call seed_costs,release)
	ctest --preset release -j $(JOBS)

test-containers: build
	ctest --preset release -L container

test-sanitizers: deps
	cmake --preset asan-ubsan
	cmake --build --preset asan-ubsan -j $(JOBS)
	$(call seed_costs,asan-ubsan)
	ctest --preset asan-ubsan -j $(JOBS)

test-tsan: deps
	cmake --preset tsan
	cmake --build --preset tsan -j $(JOBS)
	ctest --preset tsan -j $(JOBS)

fuzz: deps
	JOBS=$(JOBS) scripts/run-fuzzers $(FUZZ_SECONDS)

test: test-release test-sanitizers

format:
	git ls-files '*.cpp' '*.hpp' | xargs clang-format -i

clean:
	rm -rf build out
