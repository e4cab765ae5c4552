"""``python -m maglev.cli`` runs the ``maglev`` command."""

import sys

from . import main

sys.exit(main())
