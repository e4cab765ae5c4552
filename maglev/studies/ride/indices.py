"""The ride indices now live in :mod:`maglev.comfort.indices` (shared with the whole car); these names stay
importable from here."""

from ...comfort.indices import *  # noqa: F403
from ...comfort.indices import __all__  # noqa: F401
