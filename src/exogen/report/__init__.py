"""Conclusions -> things people read: figures, tables, HTML and Markdown report."""
