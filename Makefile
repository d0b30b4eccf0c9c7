# The two commands of the README's quick start, as thin wrappers over the CMake presets.
#   make run   installs what is missing, builds, and runs the main job on the bundled sample
#   make test  installs what is missing, builds, and runs every test (release, then the sanitizer unit tests)

SAMPLE := assets/samples/vase
OUT    ?= out/sample
JOBS   ?= $(shell nproc)

.PHONY: deps build run test test-release test-sanitizers format clean

deps:
	scripts/install-deps

build: deps
	cmake --preset release
	cmake --build --preset release -j $(JOBS)

run: build
	./build/release/bin/easel run $(SAMPLE)/left.jpg $(SAMPLE)/right.jpg \
	  --background-left $(SAMPLE)/background_left.jpg --background-right $(SAMPLE)/background_right.jpg \
	  --calibration $(SAMPLE)/stereo.yml --out $(OUT) --force --no-resume

test-release: build
	ctest --preset release -j $(JOBS)

test-sanitizers: deps
	cmake --preset asan-ubsan
	cmake --build --preset asan-ubsan -j $(JOBS)
	ctest --preset asan-ubsan -j $(JOBS)

test: test-release test-sanitizers

format:
	git ls-files '*.cpp' '*.hpp' | xargs clang-format -i

clean:
	rm -rf build out
