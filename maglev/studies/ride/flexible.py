"""Monte Carlo samples on the flexible guideway: Study C's multi-span travel run over a rough rail.

The vehicle travels over as many simply supported spans as the run needs
(:mod:`maglev.timedomain.travel`, the spans' first ``n_modes`` modes
each); the rail profile adds to the bending beam under the magnet, so the gap
is ``s = z_e - w(vt, t) - z_r(vt)`` (:func:`maglev.models.coupled.rail_offsets`).
The span-passing excitation (the loaded span's sag and the slope kinks at the
piers) and the roughness act together. The run starts at rest on the first
span with the rail faded in over the first half of a lead-in of
``max(2 s, 2 spans)``, which the indices leave out. Every span passage has
``max(450, 24 L / lambda_min)`` steps (the trapezoidal rule of the travel run,
at least 24 per shortest wavelength); the samples advance together, a few at a
time.
"""

from __future__ import annotations

import math

import numpy as np

from ...errors import ParameterError
from ...models.coupled import CoupledParams, rail_offsets, require_stable_equilibrium
from ...models.irregularity import Irregularity, MeasuredProfile
from ...timedomain import travel as stepping
from ...timedomain.travel import SWEEP_STEPS
from .results import BATCH, LEAD_TIME, SampleGroup
from .verdict import sample_verdict

LEAD_SPANS = 2
STEPS_PER_WAVELENGTH = 24
MAX_SPANS = 200
MAX_STEPS = 3_000_000  # steps of all samples together


def _layout(p: CoupledParams, irr: Irregularity, length: float, samples: int) -> tuple[float, int, int]:
    """``(lead [m], spans, steps per span)`` of a run over ``length`` metres after its lead-in."""
    lead = max(LEAD_TIME * p.v, LEAD_SPANS * p.span)
    spans = int(math.ceil((lead + length) / p.span))
    if spans > MAX_SPANS:
        raise ParameterError(f"a run of {length:g} m on the flexible guideway needs {spans} spans of {p.span:g} m "
                             f"(at most {MAX_SPANS}): shorten --length")
    sps = max(SWEEP_STEPS, int(math.ceil(STEPS_PER_WAVELENGTH * p.span * irr.band[1] / (2 * math.pi))))
    if spans * sps * samples > MAX_STEPS:
        raise ParameterError(f"{samples} samples over {spans} spans need {spans * sps * samples} steps "
                             f"(at most {MAX_STEPS}): fewer samples or a shorter run")
    return lead, spans, sps


def _fade(x: np.ndarray, z: np.ndarray, dz: np.ndarray, width: float) -> tuple[np.ndarray, np.ndarray]:
    """The profile faded in over ``0 <= x <= width`` by a half cosine (its slope by the product rule)."""
    r = np.clip(x / width, 0.0, 1.0)
    w = 0.5 - 0.5 * np.cos(math.pi * r)
    dw = np.where(r < 1.0, 0.5 * math.pi / width * np.sin(math.pi * r), 0.0)
    return w * z, w * dz + dw * z


def flexible_records(p: CoupledParams, irr: Irregularity, seeds: list, length: float, force: str):
    """The flexible guideway's sample source: the samples' records, a :class:`~.results.SampleGroup` of
    :data:`BATCH` samples at a time; ``out (S, steps + 1, 8)`` holds the car-body acceleration, ``s``, the
    current deviation, ``dF``, ``z_c, z_f, z_e`` and the beam under the magnet."""
    lead, spans, sps = _layout(p, irr, length, len(seeds))
    pp = p.replace(n_spans=float(spans))
    require_stable_equilibrium(pp)
    travelled = spans * p.span
    x = p.span / sps * np.arange(spans * sps + 1)
    for a in range(0, len(seeds), BATCH):
        if isinstance(irr.spectrum, MeasuredProfile):
            chunk = [irr.sample(travelled, repeat=True)]
        else:
            chunk = [irr.sample(2.0 * travelled, seed) for seed in seeds[a:a + BATCH]]
        yield _group(pp, force, chunk, x, lead, spans, sps)


def _group(pp: CoupledParams, force: str, chunk: list, x: np.ndarray, lead: float, spans: int, sps: int):
    """One group of samples through the travel engine (see :func:`flexible_records`)."""
    g = stepping.Guideway(pp, force, "vehicle", np.full(len(chunk), pp.v))
    offs = [rail_offsets(pp, *_fade(x, *smp.at(x), 0.5 * lead)) for smp in chunk]
    g.set_rail(np.stack([o[0] for o in offs], axis=1), np.stack([o[1] for o in offs], axis=1))
    res = stepping.run(g, spans, sps)
    out = np.full((len(chunk), x.size, 8), np.nan)
    out[:, :, 0] = res.acc.T
    out[:, :, 1], out[:, :, 2], out[:, :, 3] = res.rec[:, :, 1].T, res.rec[:, :, 3].T, res.rec[:, :, 0].T
    out[:, :, 4:7] = np.transpose(res.rec[:, :, 4:7], (1, 0, 2))
    out[:, :, 7] = res.rec[:, :, 2].T
    dt = pp.span / (pp.v * sps)
    k0 = int(round(lead / pp.span * sps))
    statuses, messages = [], []
    for j in range(len(chunk)):
        st, msg = sample_verdict(pp, force, res.status[j], int(res.last[j]), x.size - 1, out[j, k0:], dt, lead)
        statuses.append(st)
        messages.append(msg)
    return SampleGroup(dt, k0, out, statuses, messages, chunk)


__all__ = ["LEAD_TIME", "LEAD_SPANS", "STEPS_PER_WAVELENGTH", "flexible_records"]
