"""Everything that knows about LIGGGHTS: the binary (profile), inputs (templates, meshes) and outputs (parsers)."""
