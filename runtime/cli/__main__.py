"""``python -m groundres.runtime.cli``: the same as the ``groundres`` command."""

import sys

from . import main

sys.exit(main())
