"""``python -m anadyn.cli …``: the same as the ``anadyn`` command."""
import sys

from anadyn.cli import main

sys.exit(main())
