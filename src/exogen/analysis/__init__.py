"""Results table -> conclusions: generalizability graphs, scores, rankings."""
