// calibration library (SPEC §7)
