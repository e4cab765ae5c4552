"""Method (b): Monte Carlo samples through the nonlinear model, on the rigid or the flexible guideway.

Each sample is one seeded profile (:meth:`maglev.models.irregularity.Irregularity.sample`)
travelled at speed ``v`` over ``length`` metres; the indices of the samples
are averaged and given a 95 % confidence interval (Student's t over the
samples; RMS values through their mean squares, :func:`.indices.combine`).

Rigid guideway (:func:`rigid_records`): the compiled TR-BDF2 integrator of the
time-domain layer (:func:`maglev.timedomain.integrate`) with the step
``h = min(1 ms, 1 / (40 f_max))``, ``f_max = v / lambda_min`` the highest
frequency the rail excites. A sample is drawn periodic over twice the travelled
distance, so that the run is a window of a longer random profile (its indices
vary from sample to sample as a record's do), and the run starts on the
linearised loop's periodic response to that profile, so a linear force has no
start-up transient at all; the nonlinear force models run :data:`LEAD_TIME`
seconds more first, which the indices leave out.

Flexible guideway: :mod:`.flexible` (the multi-span travel run with the rail
profile added to the bending beam).
"""

from __future__ import annotations

import math
import time

import numpy as np

from ...comfort.indices import Indices, combine, from_record, t_quantile
from ...comfort.verdict import limits
from ...errors import ParameterError
from ...models.coupled import CoupledParams
from ...models.irregularity import Irregularity, MeasuredProfile, ProfileSample
from ...parameters import number
from ...status import Status
from ...timedomain import FirstOrderSystem, integrate
from .model import RideModel, speed_params
from .results import BATCH, LEAD_TIME, RideResult, RideSeries, SampleGroup
from .verdict import sample_verdict, summarise

DT_MAX = 1e-3  # [s] largest time step
STEPS_PER_PERIOD = 40  # steps per period of the shortest wavelength's excitation
MAX_SAMPLES = 1000
MAX_STEPS = 1_000_000  # steps of one sample
MAX_TOTAL_STEPS = 40_000_000  # steps of all samples of a run together
DEFAULT_LENGTH = 2000.0  # [m]


def check_samples(seeds, length) -> tuple[int, float]:
    """The number of samples (1..1000) and the length travelled per sample (> 0 m)."""
    n = number(seeds, "seeds", positive=True, integer=True, maximum=MAX_SAMPLES)
    return int(n), number(length, "length", positive=True)


def time_step(v: float, irr: Irregularity) -> float:
    """The fixed step [s]: 1 ms, or 40 steps per period of the shortest wavelength's excitation."""
    f_max = v * irr.band[1] / (2 * math.pi)
    return min(DT_MAX, 1.0 / (STEPS_PER_PERIOD * f_max))


def initial_state(model: RideModel, sample: ProfileSample, band: tuple[float, float]) -> np.ndarray:
    """The linearised loop's periodic response to ``sample`` (its spatial frequencies in ``band``) and to the
    periodic lift, at ``t = 0``."""
    n = sample.z.size
    X = np.fft.rfft(sample.z)
    lo, hi = band
    W = 2 * math.pi * np.arange(X.size) / sample.length
    k = np.flatnonzero((W >= lo * (1 - 1e-9)) & (W <= hi * (1 + 1e-9)))
    k = k[(k > 0) & (k < n // 2)]
    y0 = np.zeros(6)
    if k.size:
        c = 2.0 * X[k] / n  # z_r(x) = Re sum c_k exp(j Omega_k x)
        w = model.v * 2 * math.pi * k / sample.length
        H = model.state_response(w)
        y0[:3] = np.real(H.T @ c)
        y0[3:] = np.real((1j * w[:, None] * H).T @ c)
    if model.lift_f is not None:
        wl = 2 * math.pi * model.lift_f
        Hl = model.params.A0 * model.lift_state_response(wl)  # q(t) = Im(A0 H e^{j w t})
        y0[:3] += Hl.imag
        y0[3:] += wl * Hl.real
    return y0


def _run_kernel(model: RideModel, ts: FirstOrderSystem, samples: list[ProfileSample], band, h: float, steps: int,
                x0: float):
    """Every sample through the time-domain driver's TR-BDF2: a :class:`~maglev.timedomain.TimeRun` whose
    ``y`` is ``(S, steps + 1, 7)``."""
    v = model.v
    rail = [lambda tt, smp=smp: model.rail_offsets(*smp.at(x0 + v * tt)) for smp in samples]
    y0 = np.array([initial_state(model, smp, band) for smp in samples])
    return integrate(ts, h * np.arange(steps + 1), y0, magnet=model.magnet, method="trbdf2", rail=rail, record=3)


def chunks(seeds: list, size: int = BATCH):
    """``seeds`` in consecutive groups of at most ``size`` (samples run together, a group at a time)."""
    return [seeds[i:i + size] for i in range(0, len(seeds), size)]


def rigid_records(model: RideModel, irr: Irregularity, seeds: list, length: float):
    """The rigid guideway's sample source: the samples' records, a :class:`~.results.SampleGroup` of at most
    :data:`BATCH` samples at a time."""
    v = model.v
    lead = 0.0 if model.force == "linear" else LEAD_TIME * v
    travelled = lead + length
    h = time_step(v, irr)
    total = max(int(math.ceil(travelled / v / h)), 8) * len(seeds)
    if total > MAX_TOTAL_STEPS:
        raise ParameterError(f"{len(seeds)} samples over {length:g} m at {v * 3.6:g} km/h need {total} time steps "
                             f"(at most {MAX_TOTAL_STEPS}): fewer samples or a shorter run")
    for group in chunks(seeds):
        if isinstance(irr.spectrum, MeasuredProfile):
            samples = [irr.sample(travelled, repeat=True)]
        else:
            samples = [irr.sample(2.0 * travelled, seed) for seed in group]
        yield run_samples(model, samples, irr.band, travelled, lead, h)


def run_samples(model: RideModel, samples: list[ProfileSample], band: tuple[float, float], travelled: float,
                lead: float, h: float) -> SampleGroup:
    """Rail ``samples`` (spatial frequencies in ``band``) travelled over ``travelled`` metres in steps of about
    ``h``, starting on the linearised loop's periodic response; the first ``lead`` metres are left out of the
    verdict. Returns their :class:`~.results.SampleGroup` (``out`` is ``(S, steps + 1, 7)``)."""
    v = model.v
    steps = max(int(math.ceil(travelled / v / h)), 8)
    if steps > MAX_STEPS:
        raise ParameterError(f"{travelled:g} m at {v * 3.6:g} km/h need {steps} time steps (at most {MAX_STEPS}): "
                             "a shorter run")
    h = travelled / v / steps
    run = _run_kernel(model, model.system(), samples, band, h, steps, 0.0)
    k0 = int(round(lead / v / h))
    statuses, messages = [], []
    for m in range(len(samples)):
        st, msg = sample_verdict(model.params, model.force, run.status[m], int(run.last[m]), steps, run.y[m, k0:], h,
                                 lead)
        statuses.append(st)
        messages.append(msg)
    out = run.y
    return SampleGroup(h, k0, out, statuses, messages, samples)


def welch_psds(records: list[np.ndarray], dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(f, acceleration PSD, gap PSD)`` per Hz, Welch estimates averaged over the samples' records."""
    from scipy.signal import welch

    n = min(r.shape[0] for r in records)
    seg = int(min(n, 2 ** math.ceil(math.log2(max(10.0 / dt, 16)))))
    f, Pa = welch(np.array([r[:n, 0] for r in records]), fs=1 / dt, nperseg=seg)
    _, Pg = welch(np.array([r[:n, 1] for r in records]), fs=1 / dt, nperseg=seg)
    return f[1:], Pa.mean(axis=0)[1:], Pg.mean(axis=0)[1:]


def montecarlo_ride(params: CoupledParams, irr: Irregularity, v_kmh: float, *, seeds=8, length=DEFAULT_LENGTH,
                    force: str = "taylor3", lift_f: float | None = None, seed0: int = 0,
                    keep_series: bool = True) -> RideResult:
    """The ride indices at ``v_kmh`` [km/h] from ``seeds`` samples over ``length`` [m] each, through the
    nonlinear model (any force model) on the rigid or the flexible guideway: one driver over two sample
    sources (:func:`rigid_records` and :func:`.flexible.flexible_records`), each yielding
    sample groups (:class:`~.results.SampleGroup`) that :class:`_Samples` gathers."""
    t0 = time.perf_counter()
    n, length = check_samples(seeds, length)
    p = speed_params(params, v_kmh)
    seed_list = [None] if isinstance(irr.spectrum, MeasuredProfile) else [int(seed0) + i for i in range(n)]
    if p.flexible:
        from .flexible import flexible_records

        groups = flexible_records(p, irr, seed_list, length, force)
    else:
        groups = rigid_records(RideModel(p, force, lift_f), irr, seed_list, length)
    acc = _Samples(p, force, keep_series)
    for group in groups:
        acc.add(group)
    return acc.result(irr, v_kmh, lift_f, length, t0)


class _Samples:
    """The samples' indices, statuses, PSDs and the first good sample's time histories, group by group."""

    def __init__(self, p: CoupledParams, force: str, keep_series: bool) -> None:
        self.p, self.force, self.keep = p, force, keep_series
        self.lim = limits(p)
        self.indices: list[Indices] = []
        self.statuses: list[Status] = []
        self.messages: list[str] = []
        self.seeds: list = []
        self.psd: list = []  # (f, acceleration PSD sum, gap PSD sum, records)
        self.series: RideSeries | None = None

    def add(self, group: SampleGroup) -> None:
        dt, k0, out, statuses, messages, samples = group
        self.statuses += statuses
        self.messages += messages
        self.seeds += [s.seed for s in samples]
        good = [m for m, s in enumerate(statuses) if s in (Status.COMPLETE, Status.INVALID)]
        records = [out[m, k0:] for m in good]
        self.indices += [from_record(dt, r[:, 0], r[:, 1], r[:, 2], self.lim) for r in records]
        if records:
            f, Pa, Pg = welch_psds(records, dt)
            self.psd.append((f, Pa * len(records), Pg * len(records), len(records)))
        if self.keep and self.series is None:
            first = good[0] if good else 0
            self.series = _series(self.p, self.force, out[first], dt, k0, samples[first])

    def result(self, irr: Irregularity, v_kmh: float, lift_f, length: float, t0: float) -> RideResult:
        p, force = self.p, self.force
        if self.indices:
            ind, ci = combine(self.indices, t_quantile(len(self.indices)))
            count = sum(q[3] for q in self.psd)
            f = self.psd[0][0]
            Pa, Pg = sum(q[1] for q in self.psd) / count, sum(q[2] for q in self.psd) / count
        else:
            ind = Indices(*([math.nan] * len(Indices.names())))
            ci = {k: [math.nan, math.nan] for k in Indices.names()}
            f = Pa = Pg = np.zeros(0)
        status, msg = summarise(self.statuses, self.messages)
        if isinstance(irr.spectrum, MeasuredProfile) and length > irr.spectrum.length:
            msg += f"; the measured profile is {irr.spectrum.length:.4g} m long and repeats"
        n = len(self.statuses)
        what = (f"{n} Monte Carlo sample{'s' if n > 1 else ''} of {length:g} m at {v_kmh:g} km/h on {irr.name} "
                f"({'flexible' if p.flexible else 'rigid'} guideway, {force}): Wk-weighted {ind.acc_wk_rms:.3g} "
                f"m/s^2; {msg}")
        return RideResult(v=p.v, method="montecarlo", guideway=p.guideway, force=force, spectrum=irr.name,
                          band=irr.band, level=irr.params.level, irregularity_rms=irr.rms(), indices=ind,
                          interval=ci, f=f, acc_psd=Pa, gap_psd=Pg, samples=n, seeds=self.seeds, length=length,
                          status=status, success=status == Status.COMPLETE, message=what,
                          seconds=time.perf_counter() - t0, series=self.series, sample_statuses=self.statuses,
                          sample_messages=self.messages, lift_f=lift_f)


def _series(p: CoupledParams, force: str, rec: np.ndarray, dt: float, k0: int, sample: ProfileSample) -> RideSeries:
    """The first good sample's record (from the end of the lead) as time histories (the total current as the
    magnet carries it: clipped to ``[0, i_max]`` by the ``bounded`` model)."""
    rec = rec[k0:]
    ok = np.isfinite(rec[:, 0])
    rec = rec[ok]
    t = dt * np.arange(rec.shape[0])
    x = p.v * dt * (k0 + np.arange(rec.shape[0]))
    rail, _ = sample.at(x)
    beam = rec[:, 7] if rec.shape[1] > 7 else np.zeros(t.size)
    current = p.derived().I0 + rec[:, 2]
    if force == "bounded":
        current = np.clip(current, 0.0, p.i_max)
    return RideSeries(t=t, x=x, rail=rail, acc=rec[:, 0], gap=rec[:, 1], current=current,
                      z_c=rec[:, 4], z_f=rec[:, 5], z_e=rec[:, 6], beam=beam, seed=sample.seed)


__all__ = ["DT_MAX", "STEPS_PER_PERIOD", "LEAD_TIME", "MAX_SAMPLES", "DEFAULT_LENGTH", "check_samples", "time_step",
           "initial_state", "chunks", "rigid_records", "run_samples", "sample_verdict", "summarise", "t_quantile",
           "welch_psds", "montecarlo_ride"]
