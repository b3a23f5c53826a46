"""The direct shear test: settings, run directories, analysis of histories and friction envelopes."""
