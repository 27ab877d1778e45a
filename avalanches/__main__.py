"""``python -m avalanches``: the same command as ``avalanches``."""

import sys

from avalanches.cli import main

sys.exit(main())
