"""``python -m exogen``: the ``exogen`` command, for when the script is not on the PATH."""

from exogen.cli.main import run

run()
