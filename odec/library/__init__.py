"""The particle shape library: samples, grains, descriptors and clumps in one SQLite file (see store.py)."""
