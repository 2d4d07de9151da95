"""The exogen command line (typer): thin wrappers that parse, call and print."""
