"""The geometry layer under grains, descriptors and clumps: spherical-harmonic basis and files, polygon
outlines and rasterisation, distance transforms. It imports nothing of odec but errors and validation."""
