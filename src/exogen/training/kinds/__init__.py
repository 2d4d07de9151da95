"""The built-in training-set kinds: one module each, naming its class ``KIND``
(``exogen.training.registry`` finds them; adding a kind is adding a module here)."""
