"""``python -m locomata``: the ``locomata`` command line."""

import sys

from locomata.cli import main

sys.exit(main())
