# wetshear — the two commands a newcomer needs: `make pipeline` and `make test`.
# Each installs missing Debian packages (make deps) and builds (make build) first.

BUILD      ?= build
JOBS       ?= $(shell nproc 2>/dev/null || echo 2)
SWEEP      ?= default
CMAKE_ARGS ?=
ifneq ($(CI),)
  CMAKE_ARGS += -DWETSHEAR_WERROR=ON
endif

.PHONY: all deps build test test-sanitize test-slow pipeline bench bench-peers accuracy docs clean help

all: build

help:
	@echo "make pipeline   run the default sweep (DEM -> calibration -> continuum -> report)"
	@echo "make test       build and run the unit and regression tests (what CI runs)"
	@echo "make deps       install the missing Debian packages listed in packages.txt"
	@echo "make build      CMake Release build into $(BUILD)/ (programs in $(BUILD)/bin)"
	@echo "make test-sanitize  ASan+UBSan build of the unit tests in build-sanitize/"
	@echo "make test-slow  long physics validation (not run by CI)"
	@echo "make bench      DEM throughput benchmarks into results/bench/ (paper and quick settings)"
	@echo "make bench-peers  wetshear against LAMMPS on one settled bed (installs Debian's lammps)"
	@echo "make accuracy   speed/accuracy study into results/accuracy/ (hours; docs/speed-accuracy.md)"
	@echo "make clean      remove build directories"

deps:
	@scripts/install-deps.sh

$(BUILD)/CMakeCache.txt: | deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_ARGS)

build: deps $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j $(JOBS)

test: build
	ctest --test-dir $(BUILD) -LE slow --output-on-failure -j $(JOBS) --timeout 900

test-slow: build
	ctest --test-dir $(BUILD) -L slow --output-on-failure --timeout 7200

test-sanitize: deps
	cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DWETSHEAR_SANITIZE=ON $(CMAKE_ARGS)
	cmake --build build-sanitize -j $(JOBS)
	ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  ctest --test-dir build-sanitize -L unit --output-on-failure -j $(JOBS) --timeout 1800

PIPELINE_JOBS ?= $(JOBS)
pipeline: build
	@/usr/bin/python3 pipelines/sweep.py pipelines/sweeps/$(SWEEP).toml --bin $(abspath $(BUILD))/bin --out results/$(SWEEP)
	@$(MAKE) --no-print-directory -j $(PIPELINE_JOBS) -f results/$(SWEEP)/sweep.mk $(if $(DRY),-n) all
	@echo "report: results/$(SWEEP)/report/report.md"

accuracy: build
	@/usr/bin/python3 pipelines/accuracy/study.py generate pipelines/accuracy/study.toml --bin $(abspath $(BUILD))/bin --out results/accuracy
	@$(MAKE) --no-print-directory -j $(PIPELINE_JOBS) -f results/accuracy/study.mk $(if $(DRY),-n) packings
	@$(MAKE) --no-print-directory -j $(PIPELINE_JOBS) -f results/accuracy/study.mk $(if $(DRY),-n) all
	@echo "report: results/accuracy/report.md"

bench: build
	$(MAKE) --no-print-directory -f pipelines/bench.mk BIN=$(abspath $(BUILD))/bin

bench-peers: build
	@scripts/install-deps.sh lammps openmpi-bin
	$(MAKE) --no-print-directory -f pipelines/bench.mk BIN=$(abspath $(BUILD))/bin peers

docs: build
	$(BUILD)/bin/wetshear-dem schema --markdown > docs/config-reference.md

clean:
	rm -rf $(BUILD) build-sanitize
