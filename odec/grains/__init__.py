"""Grains as masks: loaders for the formats odec reads (spherical-harmonic coefficient files so far)."""
