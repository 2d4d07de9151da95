"""The protocol, what is computed: the resolved study (``plan``), training sets, folds,
units and their descriptions, the work of one unit, rollouts, metrics and the results
table built from unit records."""
