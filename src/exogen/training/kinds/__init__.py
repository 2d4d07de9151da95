"""The built-in training-set kinds: one module each, its class listed in
``exogen.training.registry.BUILTIN``."""
