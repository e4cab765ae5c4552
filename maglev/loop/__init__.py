"""Loop analysis of any single-input state-feedback loop, broken at the plant input.

Generic over the plant and the controller; the studies supply their loops (Study B's ``u' = -K x``,
Study A's and Study C's PD law or state feedback on their linear models):

- :mod:`.system`: :class:`Loop` (``A, B, K, H``), the return ratio ``L = K (sI - A)^-1 B``, the closed loop at ``k K``;
- :mod:`.margins`: :func:`analyse` -> :class:`LoopAnalysis` (gain margins both ways, phase and delay margins,
  the disk margin, Ms, Mt) and the Bode / Nyquist / Gang-of-Four data;
- :mod:`.locus`: :func:`root_locus` over any scalar, poles tracked as branches;
- :mod:`.specs`: step specifications (:class:`Spec`, :func:`step_report`);
- :mod:`.robust`: corners and Monte Carlo of a box of uncertain parameters (:func:`robustness`).
"""

from __future__ import annotations

from .locus import RootLocus, gain_locus, parameter_locus, root_locus, track
from .margins import Crossing, FrequencyResponse, LoopAnalysis, analyse, frequency_response, gain_margins, summary
from .robust import METRICS, Box, Robustness, make_box, robustness
from .specs import ROW_INFO, Spec, SpecRow, StepReport, step_report
from .system import Loop, mechanical_loop

__all__ = [
    "Loop", "mechanical_loop", "analyse", "LoopAnalysis", "FrequencyResponse", "Crossing", "frequency_response",
    "gain_margins", "summary", "RootLocus", "root_locus", "track", "gain_locus", "parameter_locus", "Spec",
    "SpecRow", "StepReport", "step_report", "ROW_INFO", "Box", "Robustness", "make_box", "robustness", "METRICS",
]
