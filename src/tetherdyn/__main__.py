"""``python -m tetherdyn``: the command line (same as ``tetherdyn`` and ``python -m tetherdyn.cli``)."""
import sys

from tetherdyn.cli import main

sys.exit(main())
