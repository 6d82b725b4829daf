"""Training, held-out evaluation and knowledge-graph ablations that reproduce the paper's tables."""
