"""TaskGrasp data: the real on-disk format, an embedded procedural dataset, splits, statistics."""
