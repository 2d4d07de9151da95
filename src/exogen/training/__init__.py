"""What each model is trained on: the training-set kinds of a study (config field
``training``), one class per kind, and the training sets they yield.

A kind is a config model (its own fields, checked like every config field) with one method,
``training_sets``, that yields a participant's training sets, as scikit-learn's splitters
yield folds. The built-in kinds are the modules of ``exogen.training.kinds``, their classes
listed in ``exogen.training.registry.BUILTIN``; ``exogen.register_training_kind`` adds one
of a user's. ``docs/protocol.md`` section 5.5 has the rules.
"""
