"""The weightings now live in :mod:`maglev.comfort.weighting` (shared with the whole car); these names stay
importable from here."""

from ...comfort.weighting import *  # noqa: F403
from ...comfort.weighting import __all__  # noqa: F401
