# navforge: the two commands a user needs are `make demo` and `make test`.
# Both install what is missing (scripts/setup.sh), configure and build (Release), then run.
BUILD ?= build
# The sanitized fuzz build (tests/fuzz, clang): `make test` builds it too and fuzzes each target briefly.
FUZZ_BUILD ?= build-fuzz
JOBS ?= $(shell nproc)
NAVFORGE_SHARED ?= $(abspath ../shared)
export NAVFORGE_SHARED

.PHONY: all setup configure build tools fuzz-build test demo demo-reproducible install deb bench fuzz clean

all: build

setup:
	@bash scripts/setup.sh

configure: setup
	@cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release -DNAVFORGE_FUZZ_BUILD=$(abspath $(FUZZ_BUILD)) >/dev/null

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

# The command-line tools only (no tests, no Python module): what the demo runs.
tools: configure
	@cmake --build $(BUILD) --target tools -j $(JOBS)

# Every library again with AddressSanitizer, UBSan and libFuzzer's coverage; only the fuzz targets
# and the navforge_sim module (the tests run its thread programs on it).
fuzz-build: setup
	@cmake -S . -B $(FUZZ_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang \
	  -DCMAKE_CXX_COMPILER=clang++ -DNAVFORGE_FUZZ=ON >/dev/null
	@cmake --build $(FUZZ_BUILD) --target fuzz navforge_sim -j $(JOBS)

# ctest's fuzz_smoke runs each fuzz target of $(FUZZ_BUILD) for a few seconds.
test: build fuzz-build
	cd $(BUILD) && ctest -j $(JOBS) --output-on-failure

# The demo's world: one or two floors, plain walls and white light (a backbone trained on 12
# houses does not see through make-houses' patterns and lighting; docs/featurize.md).
# make-houses' full world: make demo HOUSE_ARGS="--floors 1-3 --rooms 4-7". The demo's CNN: a
# ResNet-18 train-backbone trains on the train houses' views; BACKBONE=random keeps it random.
HOUSE_ARGS ?= --floors 1-2 --rooms 3-4 --material-variation 0 --lighting-variation 0
BACKBONE ?= trained
demo: tools
	HOUSE_ARGS="$(HOUSE_ARGS)" BACKBONE="$(BACKBONE)" bash examples/demo.sh $(BUILD)/bin demo-out
# The demo again, trainings included, into demo-out (the first run moved to demo-out.first): every
# output but the logs has the same bytes (make test's demo_reproducible reuses the trained models).
demo-reproducible: demo
	HOUSE_ARGS="$(HOUSE_ARGS)" BACKBONE="$(BACKBONE)" bash examples/demo_reproducible.sh $(BUILD)/bin demo-out

# Everything a user runs or builds against, under PREFIX (docs/install.md): bin/, lib/ (libraries,
# CMake package, Python module and reader package), include/, share/.
PREFIX ?= /usr/local
install: build
	cmake --install $(BUILD) --prefix $(PREFIX)

# The install tree as a Debian package: $(BUILD)/packages/navforge_<version>_<arch>.deb.
deb: build
	cd $(BUILD) && cpack -G DEB

# Fuzzing (tests/fuzz, docs/robustness.md): every target runs FUZZ_SECONDS on its checked-in
# seeds and a corpus kept in $(FUZZ_BUILD)/corpus.
FUZZ_SECONDS ?= 60
fuzz: fuzz-build
	bash tests/fuzz/run.sh $(FUZZ_BUILD) $(FUZZ_SECONDS)

# Benchmarks are not tests: they take minutes and print throughput and ratios.
bench: build
	@cmake --build $(BUILD) --target benchmarks -j $(JOBS)
	/usr/bin/python3 benchmarks/bench_sample_paths.py --bin $(BUILD)/bin --shared $(NAVFORGE_SHARED)
	/usr/bin/python3 benchmarks/bench_featurize.py --bin $(BUILD)/bin
	$(BUILD)/bin/bench-speaker --shared $(NAVFORGE_SHARED)
	/usr/bin/python3 benchmarks/bench_train_speaker.py --bin $(BUILD)/bin --shared $(NAVFORGE_SHARED)
	$(BUILD)/bin/bench-feature-store --dir /tmp/navforge-bench-store
	/usr/bin/python3 benchmarks/bench_pretrain.py --bin $(BUILD)/bin --shared $(NAVFORGE_SHARED)
	$(BUILD)/bin/bench-pretrain-model
	$(BUILD)/bin/bench-mesh
	/usr/bin/python3 benchmarks/bench_scaling.py --bin $(BUILD)/bin
	$(BUILD)/bin/bench-follower --shared $(NAVFORGE_SHARED)
	/usr/bin/python3 benchmarks/bench_nav_env.py --bin $(BUILD)/bin --shared $(NAVFORGE_SHARED)
	/usr/bin/python3 benchmarks/bench_sim.py --bin $(BUILD)/bin --python $(BUILD)/python --shared $(NAVFORGE_SHARED)

clean:
	rm -rf $(BUILD) demo-out bench-out
