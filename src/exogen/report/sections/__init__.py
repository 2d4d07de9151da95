"""The report's sections, one module each. Every module has ``build(context)``, which
returns its ``Section`` (or None when the study holds nothing for it), writing its
tables and figures through ``context.writer``; ``exogen.report.build`` lists them in
reading order."""
