"""Shear-test campaigns: a TOML grid, hash-keyed run folders, local or SLURM execution, results and report."""
