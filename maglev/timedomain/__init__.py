"""The time-domain layer, beside the periodic-orbit layer (:mod:`maglev.periodic`): a first-order system
the model builds once, one driver over the compiled steppers, one result, one table of end codes.

- :mod:`.system`: :class:`FirstOrderSystem` (``A`` from the one companion matrix, the force's rows, the
  known inputs: the rail's offsets and a periodic lift);
- :mod:`.run`: :func:`integrate` (TR-BDF2 compiled, or scipy's integrators as the reference) returning a
  :class:`TimeRun` with typed :mod:`.events`;
- :mod:`.travel`: the multi-span travel engine (Study C's passages and the ride on the flexible guideway),
  over the compiled trapezoidal stepper;
- the compiled steppers themselves live in :mod:`maglev.kernels` (``trbdf2``, ``trapezoid``, ``shooting``:
  Dormand-Prince 5(4) with events and the variational matrix), their end codes and the one table to
  :class:`~maglev.status.Status` in :mod:`maglev.kernels.codes`.
"""

from .events import Ended
from .run import TimeRun, integrate
from .system import FirstOrderSystem

__all__ = ["Ended", "FirstOrderSystem", "TimeRun", "integrate"]
