"""``python -m maglev`` runs the ``maglev`` command."""

import sys

from .cli import main

sys.exit(main())
