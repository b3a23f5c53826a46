"""odec: real sand-grain shapes as overlapping discrete-element clumps, tested in LIGGGHTS."""

__version__ = "0.1.0"
