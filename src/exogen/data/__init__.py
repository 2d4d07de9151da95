"""Find, fetch, verify, load and validate recordings."""
