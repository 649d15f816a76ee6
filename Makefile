# SPDX-License-Identifier: GPL-3.0-or-later
# wetshear — the two commands a newcomer needs: `make pipeline` and `make test`.
# Each installs missing Debian packages (make deps) and builds (make build) first.

BUILD      ?= build
JOBS       ?= $(shell nproc 2>/dev/null || echo 2)
SWEEP      ?= default
RESULTS    ?= results
CMAKE_ARGS ?=
ifneq ($(CI),)
  CMAKE_ARGS += -DWETSHEAR_WERROR=ON
endif

.PHONY: all deps slurm-deps build install test test-fuzz test-sanitize test-slow test-slurm pipeline box-vs-ring bench bench-peers accuracy docs clean help

all: build

help:
	@echo "make pipeline   run the default sweep (DEM -> calibration -> continuum -> report)"
	@echo "make test       build and run the unit and regression tests (what CI runs)"
	@echo "make deps       install the missing Debian packages listed in packages.txt"
	@echo "make build      CMake Release build into $(BUILD)/ (programs in $(BUILD)/bin)"
	@echo "make install PREFIX=DIR  the three programs into DIR/bin, the scene presets into DIR/share/wetshear/scenes,"
	@echo "                the Python loader wetshear_io into DIR/lib/python3.X/dist-packages"
	@echo "make test-fuzz  fuzz suite: >= 5000 hostile inputs and faults, outcome table (docs/reliability.md)"
	@echo "make test-sanitize  ASan+UBSan build of the unit tests in build-sanitize/"
	@echo "make test-slow  long physics validation (not run by CI)"
	@echo "make test-slurm the tiny sweep through a private Slurm cluster started here (root; docs/cluster.md)"
	@echo "make bench      DEM throughput benchmarks into results/bench/ (paper and quick settings)"
	@echo "make bench-peers  wetshear against LAMMPS on one settled bed (installs Debian's lammps)"
	@echo "make box-vs-ring  the shear box against the ring at the default sweep's points (both sweeps, then docs/box-vs-ring.md)"
	@echo "make accuracy   speed/accuracy study into results/accuracy/ (hours; docs/speed-accuracy.md)"
	@echo "make clean      remove build directories"

deps:
	@scripts/install-deps.sh

# The Slurm packages (packages-slurm.txt): only for LAUNCHER=slurm and make test-slurm.
slurm-deps:
	@scripts/install-deps.sh $$(grep -vE '^\s*(#|$$)' packages-slurm.txt)

$(BUILD)/CMakeCache.txt: | deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_ARGS)

build: deps $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j $(JOBS)

PREFIX ?= /usr/local
install: build
	cmake --install $(BUILD) --prefix $(PREFIX)

# The tests run $(JOBS) at once on as many cores: OpenMP threads that wait by sleeping, not spinning,
# so that a multi-threaded test does not starve the ones beside it (unless the caller chose a policy).
test: build
	OMP_WAIT_POLICY=$${OMP_WAIT_POLICY:-passive} ctest --test-dir $(BUILD) -LE slow --output-on-failure -j $(JOBS) --timeout 900

FUZZ_CASES ?= 5000
FUZZ_SEED  ?= 20261215
test-fuzz: build
	/usr/bin/python3 tests/fuzz/fuzz.py --bin $(BUILD)/bin --work $(BUILD)/fuzz --cases $(FUZZ_CASES) --seed $(FUZZ_SEED) --jobs 2

test-slow: build
	ctest --test-dir $(BUILD) -L slow --output-on-failure --timeout 7200

# A private single-node Slurm cluster under $(BUILD)/slurm-test (tests/slurm/cluster.sh): the tiny
# sweep through it, bitwise against the local launcher, and a job stopped by SIGTERM.
test-slurm: build slurm-deps
	PYTHONPATH=$(CURDIR)/pipelines:$(CURDIR)/tests/pipelines /usr/bin/python3 tests/slurm/test_slurm.py $(CURDIR) $(abspath $(BUILD))

test-sanitize: deps
	cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DWETSHEAR_SANITIZE=ON $(CMAKE_ARGS)
	cmake --build build-sanitize -j $(JOBS)
	ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  ctest --test-dir build-sanitize -L unit --output-on-failure -j $(JOBS) --timeout 1800

# LAUNCHER=slurm: every DEM run and the fill is a Slurm job, all submitted at once (make -j
# SLURM_JOBS); SLURM_ARGS, SLURM_PARTITION, SLURM_ACCOUNT, SLURM_SAFETY, SLURM_TIME_LIMIT and
# SLURM_RATE tune the requests (docs/cluster.md). DRY=1 prints the job scripts and core-hours.
LAUNCHER   ?= local
SLURM_JOBS ?= 256
ifeq ($(LAUNCHER),slurm)
  PIPELINE_JOBS ?= $(SLURM_JOBS)
else
  PIPELINE_JOBS ?= $(JOBS)
endif
pipeline: build $(if $(filter slurm,$(LAUNCHER)),slurm-deps)
	@/usr/bin/python3 pipelines/sweep.py pipelines/sweeps/$(SWEEP).toml --bin $(abspath $(BUILD))/bin --out $(RESULTS)/$(SWEEP) --launcher $(LAUNCHER) $(if $(SHARE),--share $(SHARE)) $(if $(KEEP),--keep $(KEEP)) --jobs $(PIPELINE_JOBS)
ifeq ($(LAUNCHER)$(if $(DRY),-dry),slurm-dry)
	@$(MAKE) --no-print-directory -f $(RESULTS)/$(SWEEP)/sweep.mk -n all | /usr/bin/python3 pipelines/slurm/launch.py dry $(RESULTS)/$(SWEEP)/slurm-dry.jsonl
else
	@$(MAKE) --no-print-directory -j $(PIPELINE_JOBS) -f $(RESULTS)/$(SWEEP)/sweep.mk $(if $(DRY),-n) all
	@echo "report: $(RESULTS)/$(SWEEP)/report/report.md"
endif

# Both sweeps are make-resumable: a finished one costs nothing here.
box-vs-ring: build
	@$(MAKE) --no-print-directory pipeline SWEEP=default
	@$(MAKE) --no-print-directory pipeline SWEEP=box-default
	/usr/bin/python3 pipelines/box_ring.py --box $(RESULTS)/box-default --ring $(RESULTS)/default --bin $(abspath $(BUILD))/bin \
	  --scene pipelines/scenes/quick.toml --out docs/box-vs-ring --page docs/box-vs-ring.md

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
