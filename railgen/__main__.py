"""``python -m railgen``: the command line (as the ``railgen`` script)."""
import sys

from .cli import main

sys.exit(main())
