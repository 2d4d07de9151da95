"""What a user asks for: the study config (``StudyConfig``), how it runs (``RunOptions``),
the presets, the planner's and the grid's own fields, and their one-line errors.

Every layer that reads a config imports it from here; nothing here computes a number,
so no unit key hashes this package (``exogen.store.identity``)."""
