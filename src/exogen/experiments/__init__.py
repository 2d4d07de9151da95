"""Studies that drive the evaluation and the analyses: one study (``study``), and the
grid of evaluation choices around it (``sensitivity``)."""
