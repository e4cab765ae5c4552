"""Study B, the nonlinear closed loop: scenarios, one run, and the analyse-then-simulate sequence.

:func:`simulate` composes the pieces: validate the input, set up the scenario
(plant, precompensation, initial state, reference and disturbance), build the
model's closed-loop right-hand side, integrate it with
:func:`maglev.timeint.integrate` (piecewise across the reference step or gust,
terminal events for a closing gap and lost levitation) and measure the run
(:class:`~.metrics.RunIndices`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from ... import timeint
from ...errors import ParameterError, UnstableEquilibriumError
from ...models.guideway import GuidewayParams, Plant, closed_loop_rhs, coil_voltage, command_current, magnet_force
from ...results import Column, Table
from ...status import Status
from .design import (
    DEFAULT_INITIAL_GAP,
    DISTURBANCE_SHARE,
    SCENARIOS,
    ClosedLoopAnalysis,
    OpenLoopAnalysis,
    check_current,
    closed_loop,
    open_loop,
    positive,
    precompensation,
    resolve_gain,
)
from .metrics import RunIndices

#: Units of the run's series and indices (the JSON forms name them; the table carries them in its header).
SIM_UNITS = {"t": "s", "gap": "m", "z_e": "m", "z_g": "m", "current": "A", "force": "N", "voltage": "V",
             "alpha": "m*s", "beta": "m*s", "gamma": "m*s", "ripple": "m", "settling_time": "s", "reach_time": "s"}

#: Event kinds that end a run, with the status they give it.
EVENT_STATUS = {"gap_closed": Status.GAP_CLOSED, "levitation_lost": Status.STOPPED,
                "solver_failed": Status.FAILED, "diverged": Status.DIVERGED}


@dataclass
class GuidewaySim:
    """A nonlinear closed-loop run. Arrays on the output grid ``t`` [s], SI units."""

    t: np.ndarray
    gap: np.ndarray  #: z = z_e - z_g [m]
    z_e: np.ndarray  #: magnet position from the unloaded rail [m]
    z_g: np.ndarray  #: beam displacement at the magnet [m]
    current: np.ndarray  #: coil current [A]
    force: np.ndarray  #: magnet force C i^2 / z^2 [N]
    indices: dict  #: alpha, beta, gamma [m*s]
    ripple: dict  #: magnet, gap, beam [m]: max deviation after ripple_start (None if the run ended before)
    settling_time: float | None  #: last exit of the gap from the band [s]; None if not settled
    reach_time: float | None  #: first entry of the gap into the band [s]
    stable: bool  #: linear loop stable and the run ended without an event
    events: list  #: [{"kind", "t", "message"}]
    message: str
    success: bool
    scenario: str = "liftoff"
    current_source: str = "ideal"
    K: np.ndarray = field(default_factory=lambda: np.zeros(4))
    closed_loop_poles: np.ndarray = field(default_factory=lambda: np.zeros(0))
    reference: float = 0.0  #: final gap reference z0 + r [m]
    z_e_ref: float = 0.0  #: magnet reference position z_ref + g0 [m]
    g0: float = 0.0  #: static beam deflection phi^2 F0 / omega1^2 [m]
    ripple_start: float = 0.5
    settle_band: float = 0.0
    voltage: np.ndarray | None = None  #: coil voltage [V] (current="coil" only)
    z_e_dot: np.ndarray | None = None
    z_g_dot: np.ndarray | None = None
    coil_model: str = "paper"
    seconds: float = 0.0
    status: Status = Status.COMPLETE  #: COMPLETE, or why the run ended early (GAP_CLOSED, STOPPED, ...)

    def table(self) -> Table:
        """The time series with units: the one CSV form (CLI ``--csv``, dashboard, recordings)."""
        cols = [Column("t", "s", self.t), Column("gap", "m", self.gap), Column("z_e", "m", self.z_e),
                Column("z_g", "m", self.z_g), Column("current", "A", self.current),
                Column("force", "N", self.force)]
        if self.voltage is not None:
            cols.append(Column("voltage", "V", self.voltage))
        return Table(tuple(cols))

    def to_dict(self) -> dict:
        d = {
            "status": self.status.value,
            "t": self.t, "gap": self.gap, "z_e": self.z_e, "z_g": self.z_g,
            "current": self.current, "force": self.force,
            "indices": self.indices, "ripple": self.ripple,
            "settling_time": self.settling_time, "reach_time": self.reach_time,
            "stable": self.stable, "events": self.events, "message": self.message,
            "success": self.success, "scenario": self.scenario,
            "current_source": self.current_source, "coil_model": self.coil_model,
            "K": self.K, "closed_loop_poles": self.closed_loop_poles,
            "reference": self.reference, "z_e_ref": self.z_e_ref, "g0": self.g0,
            "ripple_start": self.ripple_start, "settle_band": self.settle_band,
        }
        if self.voltage is not None:
            d["voltage"] = self.voltage
        return d


@dataclass(frozen=True)
class Scenario:
    """A scenario set up for one gain: plant, control law, initial state, reference and disturbance."""

    name: str
    plant: Plant
    K: np.ndarray
    pre: float  #: precompensation M + K N [A/m]
    y0: np.ndarray  #: absolute initial state (z_g, z_g', z_e, z_e'[, i])
    r_time: float  #: the gap reference steps to r_value at this time [s]
    r_value: float  #: reference step [m] (0 unless scenario "step")
    d_value: float  #: disturbance force on the magnet [N, positive down]
    d_start: float
    d_end: float
    i_max: float
    u_max: float
    coil: bool

    def reference(self, t: float) -> float:
        return self.r_value if t >= self.r_time else 0.0

    def disturbance(self, t: float) -> float:
        return self.d_value if self.d_start <= t < self.d_end else 0.0

    @property
    def breaks(self) -> tuple[float, ...]:
        """Times where the right-hand side jumps (integrated piecewise)."""
        if self.name == "step":
            return (self.r_time,)
        return (self.d_start, self.d_end) if self.name == "disturbance" else ()

    @property
    def t_from(self) -> float:
        """Reach and settling times are measured from the step or the gust on."""
        return {"step": self.r_time, "disturbance": self.d_start}.get(self.name, 0.0)

    def rhs(self):
        """The model's closed-loop right-hand side ``f(t, y)`` for this scenario."""
        return closed_loop_rhs(self.plant, self.K, self.pre, coil=self.coil, i_max=self.i_max,
                               u_max=self.u_max, reference=self.reference, disturbance=self.disturbance)


def _disturbance(pl: Plant, disturbance, disturbance_start, disturbance_duration) -> tuple[float, float, float]:
    d_value = float(disturbance if disturbance is not None else DISTURBANCE_SHARE * pl.weight)
    if not math.isfinite(d_value):
        raise ParameterError("disturbance must be a finite force in N")
    dur = math.inf if disturbance_duration is None else float(disturbance_duration)
    if not dur > 0.0:
        raise ParameterError(f"disturbance_duration must be > 0 s, not {dur:g}")
    return d_value, float(disturbance_start), float(disturbance_start) + dur


def _initial_state(params: GuidewayParams, pl: Plant, scenario: str, initial_gap) -> list[float]:
    if scenario == "liftoff":
        gap0 = DEFAULT_INITIAL_GAP if initial_gap is None else float(initial_gap)
        positive("initial_gap", gap0)
        return [0.0, 0.0, gap0, 0.0]  # beam unloaded at rest, magnet at rest on its skids
    gap0 = params.z0 if initial_gap is None else float(initial_gap)
    positive("initial_gap", gap0)
    return [pl.g0, 0.0, pl.g0 + gap0, 0.0]  # loaded equilibrium (gap0 = z0 by default)


def scenario_setup(params: GuidewayParams, K, scenario: str = "liftoff", initial_gap: float | None = None,
                   current: str = "ideal", i_max: float | None = None, u_max: float | None = None,
                   reference_step: float = 1e-3, step_time: float = 0.0, disturbance: float | None = None,
                   disturbance_start: float = 0.5, disturbance_duration: float | None = None) -> Scenario:
    """Validate and set up one scenario (see :func:`simulate` for the arguments)."""
    if scenario not in SCENARIOS:
        raise ParameterError(f"scenario must be one of {', '.join(SCENARIOS)}, not {scenario!r}")
    check_current(current)
    Kv = resolve_gain(K)
    pl = Plant.of(params)
    N, M = precompensation(params)
    pre = M + float(Kv @ N)
    y = _initial_state(params, pl, scenario, initial_gap)
    r_value, (d_value, d_start, d_end) = 0.0, (0.0, math.inf, math.inf)
    if scenario == "step":
        r_value = float(reference_step)
        if not math.isfinite(r_value) or params.z0 + r_value <= 0.0:
            raise ParameterError(
                f"reference_step = {r_value:g} m would ask for a gap z0 + r <= 0; it must be > {-params.z0:g} m"
            )
    elif scenario == "disturbance":
        d_value, d_start, d_end = _disturbance(pl, disturbance, disturbance_start, disturbance_duration)
    for name, v in (("i_max", i_max), ("u_max", u_max)):
        if v is not None:
            positive(name, float(v))
    imax = math.inf if i_max is None else float(i_max)
    coil = current == "coil"
    if coil:
        if pl.omega_c * pl.L0 <= pl.R:
            raise ParameterError(
                f"omega_c = {pl.omega_c:g} rad/s is too slow for the coil: the current loop needs "
                f"omega_c > R/L0 = {pl.R / pl.L0:.4g} rad/s"
            )
        r0 = r_value if step_time <= 0 else 0.0
        y = y + [command_current(pl, tuple(float(k) for k in Kv), pre, y, r0, imax)]
    return Scenario(name=scenario, plant=pl, K=Kv, pre=pre, y0=np.array(y, float), r_time=float(step_time),
                    r_value=r_value, d_value=d_value, d_start=d_start, d_end=d_end, i_max=imax,
                    u_max=math.inf if u_max is None else float(u_max), coil=coil)


def _check_run_options(params: GuidewayParams, t_end, dt_out, gap_min, gap_max, ripple_start) -> tuple[float, float]:
    """Validate the run options; returns ``(ripple_start, gap_max)`` with their defaults filled in."""
    for name, v in (("t_end", t_end), ("dt_out", dt_out), ("gap_min", gap_min)):
        positive(name, float(v))
    if ripple_start is None:
        ripple_start = min(0.5, 0.5 * float(t_end))
    if not (0.0 <= ripple_start < t_end):
        raise ParameterError(f"ripple_start = {ripple_start:g} s must lie in [0, t_end = {t_end:g} s)")
    if dt_out > t_end:
        raise ParameterError(f"dt_out = {dt_out:g} s is longer than t_end = {t_end:g} s")
    if t_end / dt_out > 2e6:
        raise ParameterError(f"t_end / dt_out = {t_end / dt_out:.3g} output samples is too many (max 2e6)")
    gmax = 5.0 * params.z0 if gap_max is None else float(gap_max)
    if not gmax > gap_min:
        raise ParameterError(f"gap_max = {gmax:g} m must exceed gap_min = {gap_min:g} m")
    return float(ripple_start), gmax


def _require_stable(params: GuidewayParams, Kv: np.ndarray, current: str) -> ClosedLoopAnalysis:
    cl = closed_loop(params, Kv, current=current, zeros=False)
    if not cl.stable:
        raise UnstableEquilibriumError(
            f"K = [{', '.join(f'{k:g}' for k in Kv)}] does not stabilise the equilibrium "
            f"({cl.message}); not integrated"
        )
    return cl


def gap_events(gap_min: float, gap_max: float) -> tuple[timeint.Event, timeint.Event]:
    """The terminal events of a run: the gap closing below ``gap_min``, or levitation lost above ``gap_max``."""
    return (
        timeint.Event("gap_closed", lambda t, y: (y[2] - y[0]) - gap_min, -1.0,
                      f"the gap closed (fell below {gap_min * 1e3:g} mm)", EVENT_STATUS["gap_closed"]),
        timeint.Event("levitation_lost", lambda t, y: gap_max - (y[2] - y[0]), -1.0,
                      f"levitation lost (gap above {gap_max * 1e3:g} mm)", EVENT_STATUS["levitation_lost"]),
    )


def _run_events(run: timeint.SimResult) -> list[dict]:
    """The run's ending as the study's event records ``{"kind", "t", "message"}``."""
    if run.events:
        e = run.events[0]
        return [{"kind": e["name"], "t": e["t"], "message": f"{e['message']} at t = {e['t']:.4f} s"}]
    if run.status == Status.COMPLETE:
        return []
    kind = "diverged" if run.status == Status.DIVERGED else "solver_failed"
    t_end = float(run.t[-1]) if run.t.size else 0.0
    return [{"kind": kind, "t": t_end, "message": f"integration failed: {run.message}"}]


def _success_message(s: Scenario, current: str, ix: RunIndices, band: float) -> str:
    msg = (f"{s.name} ({current} current): alpha {ix.indices['alpha']:.4g} m*s, "
           f"magnet ripple {ix.ripple['magnet'] * 1e3:.3g} mm, gap ripple {ix.ripple['gap'] * 1e3:.3g} mm")
    if ix.settling_time is None:
        msg += f"; the gap did not settle within ±{band * 1e3:g} mm"
    return msg


def simulate(
    params: GuidewayParams,
    K,
    *,
    scenario: str = "liftoff",
    initial_gap: float | None = None,
    t_end: float = 3.0,
    current: str = "ideal",
    i_max: float | None = None,
    u_max: float | None = None,
    reference_step: float = 1e-3,
    step_time: float = 0.0,
    disturbance: float | None = None,
    disturbance_start: float = 0.5,
    disturbance_duration: float | None = None,
    ripple_start: float | None = None,
    settle_band: float | None = None,
    gap_min: float = 1e-3,
    gap_max: float | None = None,
    dt_out: float = 1e-3,
    rtol: float = 1e-6,
    atol: float = 1e-10,
    method: str | None = None,
    allow_unstable: bool = False,
) -> GuidewaySim:
    """Nonlinear closed loop: beam mode, magnet, ``F = C i^2/z^2``, ``u' = -K x + (M + K N) r``.

    Scenarios: ``"liftoff"`` (beam unloaded at rest, magnet at rest at
    ``initial_gap``, default 16 mm, reference z0), ``"step"`` (from the loaded
    equilibrium, gap reference ``z0 + reference_step`` from ``step_time``),
    ``"disturbance"`` (from the loaded equilibrium, a force ``disturbance`` [N,
    positive down; default an upward gust of 10 % of the weight] on the magnet
    from ``disturbance_start`` for ``disturbance_duration`` s, held if None).

    ``current="ideal"``: the coil current is the command ``i0 + u'`` limited to
    ``[0, i_max]`` (the paper's design model). ``"coil"``: the command drives
    the coil voltage through an inner proportional current loop of bandwidth
    ``params.omega_c``, voltage limited to ``±u_max``; the coil equation follows
    ``params.coil_model``.

    Indices over ``[0, t_end]`` (:class:`~.metrics.RunIndices`): alpha, beta,
    gamma; ``ripple`` after ``ripple_start`` (default ``min(0.5 s, t_end/2)``);
    ``reach_time`` / ``settling_time`` in ``±settle_band`` (default 2 % of z0).
    Output every ``dt_out`` s.

    Raises :class:`UnstableEquilibriumError` before integrating when the
    linearised closed loop is unstable, unless ``allow_unstable``: then the
    run goes on until the gap closes (status ``GAP_CLOSED``, the magnet
    strikes the rail), the magnet falls away (``DIVERGED``) or ``t_end``
    (``UNSTABLE``), never a success. The gap falling below ``gap_min``
    (status ``GAP_CLOSED``) or rising above ``gap_max`` (default ``5 z0``:
    levitation lost, status ``STOPPED``) ends the run and is reported in
    ``events`` (``success=False``), never as NaN.
    """
    t0 = time.perf_counter()
    Kv = resolve_gain(K)
    ripple_start, gmax = _check_run_options(params, t_end, dt_out, gap_min, gap_max, ripple_start)
    band = 0.02 * params.z0 if settle_band is None else float(settle_band)
    positive("settle_band", band)
    cl = (closed_loop(params, Kv, current=current, zeros=False) if allow_unstable
          else _require_stable(params, Kv, current))
    s = scenario_setup(params, Kv, scenario, initial_gap, current, i_max, u_max, reference_step, step_time,
                       disturbance, disturbance_start, disturbance_duration)
    gap_start = s.y0[2] - s.y0[0]
    if not (gap_min < gap_start < gmax):
        raise ParameterError(f"initial gap {gap_start * 1e3:g} mm must lie between gap_min = {gap_min * 1e3:g} mm "
                             f"and gap_max = {gmax * 1e3:g} mm")
    if method is None:
        method = "RK45" if float(np.max(np.abs(cl.poles))) * 0.02 < 50.0 else "LSODA"
    run = timeint.integrate(s.rhs(), s.y0, t_end, breaks=s.breaks, events=gap_events(gap_min, gmax),
                            t_eval=np.linspace(0.0, t_end, int(round(t_end / dt_out)) + 1), method=method,
                            rtol=rtol, atol=atol, max_step=min(0.05, t_end / 20))
    sim = _assemble(params, s, run, cl, current=current, ripple_start=ripple_start, band=band, t0=t0)
    return sim if cl.stable else _unstable_outcome(sim)


def _unstable_outcome(sim: GuidewaySim) -> GuidewaySim:
    """An unstable loop run on request: GAP_CLOSED, DIVERGED (fell away or blew up) or UNSTABLE; never a success."""
    kind = sim.events[0]["kind"] if sim.events else None
    status = {"gap_closed": Status.GAP_CLOSED, "levitation_lost": Status.DIVERGED,
              "diverged": Status.DIVERGED, "solver_failed": Status.FAILED}.get(kind, Status.UNSTABLE)
    ending = sim.message if sim.events else f"the gap stayed open up to t = {float(sim.t[-1]):g} s"
    return replace(sim, status=status, success=False, stable=False,
                   message=f"unstable closed loop, run on request: {ending}")


def _assemble(params: GuidewayParams, s: Scenario, run: timeint.SimResult, cl: ClosedLoopAnalysis, *,
              current: str, ripple_start: float, band: float, t0: float) -> GuidewaySim:
    """Outputs (current, force, voltage), indices and message of an integrated run."""
    t, Y, pl = run.t, run.y, s.plant
    zg, vg, ze, ve = Y[0], Y[1], Y[2], Y[3]
    gap = ze - zg
    r_t = np.where(t >= s.r_time, s.r_value, 0.0)
    ic = command_current(pl, s.K, s.pre, (zg, vg, ze, ve), r_t, s.i_max)
    i = Y[4] if s.coil else ic
    events = _run_events(run)
    ix = RunIndices.of(t, gap, ze, zg, z_ref=params.z0 + r_t, g0=pl.g0, t_from=s.t_from,
                       ripple_start=ripple_start, band=band, ended=bool(events))
    ok = not events
    msg = _success_message(s, current, ix, band) if ok else "; ".join(e["message"] for e in events)
    return GuidewaySim(
        t=t, gap=gap, z_e=ze, z_g=zg, current=np.asarray(i, float), force=magnet_force(params.C, i, gap),
        indices=ix.indices, ripple=ix.ripple, settling_time=ix.settling_time, reach_time=ix.reach_time,
        stable=ok, events=events, message=msg, success=ok, scenario=s.name,
        current_source=current, K=s.K, closed_loop_poles=cl.poles,
        reference=float(params.z0 + s.r_value), z_e_ref=float(params.z0 + s.r_value + pl.g0),
        g0=pl.g0, ripple_start=ripple_start, settle_band=band,
        voltage=coil_voltage(pl, ic, i, s.u_max) if s.coil else None,
        z_e_dot=ve, z_g_dot=vg, coil_model=params.coil_model, seconds=time.perf_counter() - t0,
        status=EVENT_STATUS[events[0]["kind"]] if events else Status.COMPLETE,
    )


@dataclass
class GuidewayRun:
    """Closed-loop analysis, then (if stable) the nonlinear run: what the dashboard shows for one K."""

    loop: ClosedLoopAnalysis  #: closed-loop poles and zeros on the chosen current source
    open_loop: OpenLoopAnalysis
    sim: GuidewaySim | None  #: None when the loop is unstable (not integrated)
    status: Status  #: UNSTABLE, or the run's status
    success: bool
    message: str
    params: GuidewayParams | None = None

    @property
    def open_poles(self) -> np.ndarray:
        """Open-loop poles of the model the loop is closed on (reduced for the ideal source)."""
        return np.asarray(self.open_loop.poles4 if self.loop.current == "ideal" else self.open_loop.poles)

    def to_dict(self) -> dict:
        """The one JSON form of an analysed run: parameters, units, loop, open-loop poles and the run."""
        return {"status": self.status.value, "success": self.success, "message": self.message,
                "parameters": self.params.as_dict() if self.params is not None else None, "units": SIM_UNITS,
                "loop": self.loop, "open_loop_poles": self.open_poles, "sim": self.sim}


def analyse_and_simulate(params: GuidewayParams, K, *, allow_unstable: bool = False, **sim_kwargs) -> GuidewayRun:
    """Closed-loop analysis of ``K``; an unstable loop is refused (status UNSTABLE), a stable one simulated.

    With ``allow_unstable`` an unstable loop is simulated too, until the gap
    closes (see :func:`simulate`; status GAP_CLOSED, DIVERGED or UNSTABLE,
    never a success). ``sim_kwargs`` go to :func:`simulate` (``current``
    also selects the analysed loop). Bad input still raises :class:`ParameterError`.
    """
    loop = closed_loop(params, K, current=sim_kwargs.get("current", "ideal"))
    ol = open_loop(params)
    if not loop.stable and allow_unstable:
        sim = simulate(params, loop.K, allow_unstable=True, **sim_kwargs)
        return GuidewayRun(loop, ol, sim, sim.status, False, sim.message, params)
    if not loop.stable:
        return GuidewayRun(loop, ol, None, Status.UNSTABLE, False, f"not simulated: closed loop {loop.message}",
                           params)
    try:
        sim = simulate(params, loop.K, **sim_kwargs)
    except UnstableEquilibriumError as exc:  # simulate's own check refused it (e.g. stable only on the ideal source)
        return GuidewayRun(loop, ol, None, Status.UNSTABLE, False, str(exc), params)
    return GuidewayRun(loop, ol, sim, sim.status, sim.success, sim.message, params)
