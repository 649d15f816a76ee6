# SPDX-License-Identifier: GPL-3.0-or-later
# make bench: DEM throughput of the sheared `paper` wedge (issue 8), written to results/bench/,
# at the paper's settings, at f_rot 0.05 and dt 0.05 t_col ("quick": rebuilds every ~30 steps) and at the
# `reference` preset's f_rot 0.025 and dt 0.1 t_col (as far per step).
# One settled packing of the 30 degree wedge; wider wedges (60, 120 degrees) are rotated
# copies of it (wetshear-dem bench --replicate). A 7.5 degree wedge (its own packing; several
# periodic images at the inner wall) is the small case, so the set spans ~3.4k to ~54k particles.
BIN ?= build/bin
OUT := results/bench
PY := /usr/bin/python3
NARROW := 7.5

.PHONY: all peers
all: $(OUT)/bench.csv
# make bench-peers: LAMMPS settles a bed, both programs integrate it (pipelines/bench/peers.py);
# always re-measured (the bed itself is kept while its inputs are unchanged).
peers: $(OUT)/paper_pack.h5
	$(PY) pipelines/bench/peers.py --bin $(BIN) --packing $(OUT)/paper_pack.h5 --out $(OUT) --scalar

$(OUT)/paper_pack.h5: pipelines/scenes/paper.toml
	@mkdir -p $(OUT)
	$(BIN)/wetshear-dem fill --config pipelines/scenes/paper.toml --out $@

$(OUT)/paper_pack_$(NARROW).h5: pipelines/scenes/paper.toml
	@mkdir -p $(OUT)
	$(BIN)/wetshear-dem fill --config pipelines/scenes/paper.toml --set geometry.phi_deg=$(NARROW) --out $@

$(OUT)/bench.csv: $(OUT)/paper_pack.h5 $(OUT)/paper_pack_$(NARROW).h5 pipelines/bench.py $(BIN)/wetshear-dem
	$(PY) pipelines/bench.py --bin $(BIN) --packing $(OUT)/paper_pack.h5 \
	  --narrow-packing $(OUT)/paper_pack_$(NARROW).h5 --narrow-phi $(NARROW) --out $(OUT)
