"""What is fitted on what, scored how: config, folds, metrics, protocol, runner."""
