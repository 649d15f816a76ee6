# make bench: DEM throughput of the sheared `paper` wedge (issue 8), written to results/bench/.
# Uses one settled packing of the 30 degree wedge; wider wedges (60, 120 degrees) are rotated
# copies of it (wetshear-dem bench --replicate), so the set spans ~13k to ~54k particles.
BIN ?= build/bin
OUT := results/bench
PY := /usr/bin/python3

.PHONY: all
all: $(OUT)/bench.csv

$(OUT)/paper_pack.h5: pipelines/scenes/paper.toml
	@mkdir -p $(OUT)
	$(BIN)/wetshear-dem fill --config pipelines/scenes/paper.toml --out $@

$(OUT)/bench.csv: $(OUT)/paper_pack.h5 pipelines/bench.py
	$(PY) pipelines/bench.py --bin $(BIN) --packing $(OUT)/paper_pack.h5 --out $(OUT)
