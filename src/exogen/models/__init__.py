"""Regressors by name, as scikit-learn estimators."""
