// continuum library (SPEC §8)
