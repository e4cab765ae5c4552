"""Parameters with units and provenance.

Every model parameter set is a frozen dataclass whose fields are declared with
:func:`param`, which records the SI unit, the origin (``"paper"``,
``"derived"`` or ``"assumed"``), where it comes from and, for assumed values,
why. The same metadata feeds the CLI (``--set NAME=VALUE``, ``--params FILE``),
the dashboard tooltips and the parameter tables in the docs.

Example::

    @dataclass(frozen=True)
    class Foo(ParameterSet):
        m: float = param(1.0, "kg", "paper", "Table 1", minimum=0.0)

    foo = with_overrides(Foo(), {"m": "2.5"})
"""

from __future__ import annotations

import dataclasses
import json
import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

from .errors import ParameterError

ORIGINS = ("paper", "derived", "assumed", "physical constant", "convention")


@dataclass(frozen=True)
class ParamInfo:
    """What is known about one parameter besides its value."""

    name: str
    unit: str
    origin: str
    source: str
    minimum: float | None = None  # inclusive unless exclusive_minimum
    exclusive_minimum: bool = False
    maximum: float | None = None
    choices: tuple[str, ...] | None = None  # for string-valued parameters (conventions)


def param(
    default: Any,
    unit: str,
    origin: str,
    source: str,
    *,
    minimum: float | None = None,
    exclusive_minimum: bool = False,
    maximum: float | None = None,
    choices: tuple[str, ...] | None = None,
) -> Any:
    """Declare a dataclass field with a unit and a provenance.

    ``origin`` is one of :data:`ORIGINS`; ``source`` says where the value is
    printed (paper and table/equation) or, for ``"assumed"``, the reason.
    ``minimum``/``maximum`` bound physically meaningful values.
    """
    if origin not in ORIGINS:
        raise ValueError(f"origin must be one of {ORIGINS}, not {origin!r}")
    meta = dict(
        unit=unit,
        origin=origin,
        source=source,
        minimum=minimum,
        exclusive_minimum=exclusive_minimum,
        maximum=maximum,
        choices=choices,
    )
    return dataclasses.field(default=default, metadata={"maglev": meta})


class ParameterSet:
    """Mixin for parameter dataclasses: introspection, validation, overrides."""

    @classmethod
    def info(cls) -> dict[str, ParamInfo]:
        out = {}
        for f in dataclasses.fields(cls):  # type: ignore[arg-type]
            meta = f.metadata.get("maglev")
            if meta is None:
                continue
            out[f.name] = ParamInfo(name=f.name, **meta)
        return out

    @classmethod
    def names(cls) -> list[str]:
        return list(cls.info())

    def as_dict(self) -> dict[str, Any]:
        return {n: getattr(self, n) for n in self.names()}

    def validate(self) -> None:
        """Raise :class:`ParameterError` for a value outside its physical range or the arithmetic's."""
        for name, inf in self.info().items():
            v = getattr(self, name)
            if inf.choices is not None:
                if v not in inf.choices:
                    raise ParameterError(
                        f"{name} must be one of {', '.join(inf.choices)}, not {v!r}"
                    )
                continue
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise ParameterError(f"{name} must be a number, not {v!r}")
            _check_value(name, float(v), inf)

    def __post_init__(self) -> None:
        self.validate()

    def replace(self: P, **changes: Any) -> P:
        return with_overrides(self, changes)

    @classmethod
    def table_markdown(cls) -> str:
        """A Markdown table of the defaults with unit, origin and source."""
        default = cls()  # type: ignore[call-arg]
        rows = ["| name | value | unit | origin | source / reason |", "|---|---|---|---|---|"]
        for name, inf in cls.info().items():
            v = getattr(default, name)
            val = f"{v:.6g}" if isinstance(v, float) else str(v)
            rows.append(f"| `{name}` | {val} | {inf.unit} | {inf.origin} | {inf.source} |")
        return "\n".join(rows)


P = TypeVar("P", bound=ParameterSet)


#: the largest magnitude of any parameter: products of a dozen parameters stay finite in double precision
#: (about 1e308), so no model overflows to inf or NaN on a value it accepted
MAX_MAGNITUDE = 1e24
#: the smallest non-zero magnitude, for the same reason in a quotient
MIN_MAGNITUDE = 1e-24


def _quantity(name: str, v: float, unit: str) -> str:
    """``"kp = 2000 A/m"``; a dimensionless value (unit ``-`` or none) has no unit word."""
    unit = "" if unit.strip() in ("", "-") else f" {unit.strip()}"
    return f"{name} = {v:g}{unit}"


def _check_value(name: str, v: float, inf: ParamInfo) -> None:
    if not math.isfinite(v):
        raise ParameterError(f"{name} must be finite, not {v!r}")
    what = _quantity(name, v, inf.unit)
    if inf.minimum is not None:
        if inf.exclusive_minimum and v <= inf.minimum:
            raise ParameterError(f"{what} is non-physical: it must be > {inf.minimum:g}")
        if not inf.exclusive_minimum and v < inf.minimum:
            raise ParameterError(f"{what} is non-physical: it must be >= {inf.minimum:g}")
    if inf.maximum is not None and v > inf.maximum:
        raise ParameterError(f"{what} is out of range: it must be <= {inf.maximum:g}")
    if abs(v) > MAX_MAGNITUDE:
        raise ParameterError(f"{what} is out of range: its magnitude must be at most {MAX_MAGNITUDE:g} "
                             "(beyond it the model's arithmetic overflows)")
    if 0 < abs(v) < MIN_MAGNITUDE:
        raise ParameterError(f"{what} is out of range: its magnitude must be 0 or at least {MIN_MAGNITUDE:g} "
                             "(below it the model's arithmetic overflows in a quotient)")




def positive_number(value: Any, name: str, unit: str = "") -> float:
    """``value`` as a float, or :class:`ParameterError` unless it is a finite number > 0.

    For run arguments that are not parameters (frequencies, exaggeration
    factors, ...); ``unit`` is named in the message, e.g. ``"Hz"``.
    """
    if isinstance(value, bool):
        x = math.nan
    else:
        try:
            x = float(value)
        except (TypeError, ValueError):
            x = math.nan
    if not math.isfinite(x) or x <= 0:
        in_unit = f" in {unit}" if unit else ""
        raise ParameterError(f"{name} must be a positive, finite number{in_unit}, not {value!r}")
    return x


MAX_HARMONICS = 50


def number(value: Any, name: str, *, positive: bool = False, integer: bool = False,
           maximum: float | None = None) -> float:
    """``value`` (a number or its text) as a float (an int with ``integer``), checked.

    The one number check for run arguments (the CLI passes ``name="--f"``, the
    studies ``"f"``): :class:`ParameterError` unless it is a finite number,
    ``> 0`` with ``positive``, whole with ``integer`` and ``<= maximum``.
    """
    if isinstance(value, bool):
        raise ParameterError(f"{name} must be a number, not {value!r}")
    try:
        x = float(str(value).strip()) if isinstance(value, str) else float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a number, not {value!r}") from None
    if not math.isfinite(x):
        raise ParameterError(f"{name} must be finite, not {value!r}")
    if positive and x <= 0:
        raise ParameterError(f"{name} must be > 0, not {value!r}")
    if maximum is not None and x > maximum:
        raise ParameterError(f"{name} must be at most {maximum:g}, not {value!r}")
    if integer:
        if x != int(x):
            raise ParameterError(f"{name} must be an integer, not {value!r}")
        return int(x)
    return x


def harmonics_count(value: Any, name: str = "harmonics") -> int:
    """The number of harmonics of a harmonic balance: an integer in ``1..MAX_HARMONICS``."""
    if isinstance(value, bool):
        value = math.nan
    try:
        x = float(str(value).strip()) if isinstance(value, str) else float(value)
    except (TypeError, ValueError):
        x = math.nan
    if not (math.isfinite(x) and x == int(x) and 1 <= x <= MAX_HARMONICS):
        raise ParameterError(f"{name} must be an integer between 1 and {MAX_HARMONICS}, not {value!r}")
    return int(x)


#: the highest vehicle speed any model accepts [km/h], and why
MAX_SPEED_KMH = 1000.0
SPEED_REASON = ("its lift F ~ v^2 is incompressible aerodynamics, valid only well below the speed of sound, "
                "1235 km/h; no maglev has run faster than 603 km/h")


def speed_kmh(value: Any, name: str = "v") -> float:
    """A vehicle speed [km/h]: positive, finite and at most :data:`MAX_SPEED_KMH` (the models' range)."""
    v = positive_number(value, name, "km/h")
    if v > MAX_SPEED_KMH:
        raise ParameterError(f"{name} = {v:g} km/h is outside the model's range: at most {MAX_SPEED_KMH:g} km/h "
                             f"({SPEED_REASON})")
    return v


def port_number(value: Any, name: str) -> int:
    """A TCP port for a server: a whole number in 0..65535 (0: any free port), or one clear error."""
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= 65535:
        raise ParameterError(f"{name} {value!r} must be a port number 0..65535")
    return value


def frequency_range(low: Any, high: Any, unit: str = "Hz", names: tuple[str, str] = ("fmin", "fmax")
                    ) -> tuple[float, float]:
    """Two positive frequencies with ``low < high`` (e.g. ``fmin``, ``fmax`` in Hz)."""
    lo = positive_number(low, names[0], unit)
    hi = positive_number(high, names[1], unit)
    if hi <= lo:
        raise ParameterError(f"{names[1]} ({hi:g} {unit}) must be larger than {names[0]} ({lo:g} {unit})")
    return lo, hi


def _coerce(name: str, value: Any, inf: ParamInfo) -> Any:
    if inf.choices is not None:
        return str(value)
    if isinstance(value, bool):
        raise ParameterError(f"{name} must be a number, not {value!r}")
    if isinstance(value, (int, float)):
        return float(value)
    try:
        return float(str(value).strip())
    except ValueError:
        raise ParameterError(f"{name} must be a number, not {value!r}") from None


def with_overrides(params: P, overrides: Mapping[str, Any]) -> P:
    """A copy of ``params`` with some values changed, validated.

    Unknown names and non-numeric or non-physical values raise
    :class:`ParameterError` with a one-line reason naming the parameter.
    """
    info = params.info()
    clean: dict[str, Any] = {}
    for name, value in overrides.items():
        if name not in info:
            known = ", ".join(info)
            raise ParameterError(f"unknown parameter {name!r} (known: {known})")
        clean[name] = _coerce(name, value, info[name])
    return dataclasses.replace(params, **clean)  # type: ignore[type-var]


def parse_assignments(items: list[str] | None) -> dict[str, str]:
    """Parse ``["kp=1000", "kd=40"]`` (from repeated ``--set``) into a dict."""
    out: dict[str, str] = {}
    for item in items or []:
        if "=" not in item:
            raise ParameterError(f"--set expects NAME=VALUE, got {item!r}")
        name, value = item.split("=", 1)
        name = name.strip()
        if not name:
            raise ParameterError(f"--set expects NAME=VALUE, got {item!r}")
        out[name] = value.strip()
    return out


def load_parameter_file(path: str | Path) -> dict[str, Any]:
    """Read a flat TOML or JSON table of ``name = value`` pairs (a ``[dashboard]`` table is skipped)."""
    p = Path(path)
    if not p.is_file():
        raise ParameterError(f"parameter file {str(p)!r} does not exist")
    text = p.read_text(encoding="utf-8")
    try:
        if p.suffix.lower() == ".json":
            data = json.loads(text)
        else:
            data = tomllib.loads(text)
    except (json.JSONDecodeError, tomllib.TOMLDecodeError) as exc:
        raise ParameterError(f"cannot read parameter file {str(p)!r}: {exc}") from None
    if not isinstance(data, dict):
        raise ParameterError(f"parameter file {str(p)!r} must hold a table of name = value")
    # a [dashboard] table holds the dashboard's own settings (gains, numerics), not parameters
    data = {k: v for k, v in data.items() if k != "dashboard"}
    # allow one level of nesting, e.g. [params] or {"params": {...}}
    if len(data) == 1 and isinstance(next(iter(data.values())), dict):
        data = next(iter(data.values()))
    return data
