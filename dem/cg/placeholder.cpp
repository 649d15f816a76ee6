// coarse-graining library (SPEC §6)
