"""``python -m tetherdyn.cli``: the command line."""
import sys

from tetherdyn.cli import main

sys.exit(main())
