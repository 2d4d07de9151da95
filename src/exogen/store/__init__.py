"""Finished units on disk and their keys: the unit store, the shape a stored record must
have, and which code a key names (``identity``)."""
