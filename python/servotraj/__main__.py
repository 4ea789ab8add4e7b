"""``python -m servotraj`` is the ``servotraj`` command."""
from .cli import run

run()
