"""The parameter documents of a recording: a Markdown table and the same data as JSON.

Parameter units, origins and sources come from the parameter set itself
(:meth:`maglev.parameters.ParameterSet.info`); the derived values are the
fields of its ``derived()`` dataclass (:class:`~maglev.models.lift.LiftDerived`,
:class:`~maglev.models.guideway.GuidewayDerived`) with the units below.
"""

from __future__ import annotations

import dataclasses
import json
from typing import Any

import numpy as np

from ..parameters import ParameterSet
from ..results import to_jsonable

#: units of the fields of LiftDerived and GuidewayDerived (every field must be listed)
DERIVED_UNITS = {
    "weight": "N",
    "G": "N·m²/A²",
    "I0": "A",
    "F_L0": "N",
    "F0": "N",
    "k1": "N/A",
    "k2": "N/A²",
    "k3": "N/(A²·m)",
    "mu": "",  # expanded into mu1..mu8 with MU_UNITS
    "kp_min": "A/m",
    "i0": "A",
    "Kz": "N/m",
    "Ki": "N/A",
    "L0": "H",
    "static_deflection": "m",
    "m_g": "kg",
    "lambda5": "1/s",
    "u0": "V",
}
#: units of the expansion coefficients mu1..mu8 of the magnet force (Study A)
MU_UNITS = ("N/m", "N·s/m", "N/m²", "N·s/m²", "N·s²/m²", "N/m³", "N·s/m³", "N·s²/m³")


def fmt(v: Any) -> str:
    """A value for a table or a note: floats to 6 significant digits, arrays as lists."""
    if isinstance(v, (float, np.floating)):
        return f"{float(v):.6g}"
    if isinstance(v, (np.ndarray, list, tuple)):
        return "[" + ", ".join(fmt(x) for x in np.asarray(v).reshape(-1)) + "]"
    return str(v)


def derived_values(params: ParameterSet) -> dict[str, Any]:
    """The fields of ``params.derived()`` by name."""
    d = params.derived()
    return {f.name: getattr(d, f.name) for f in dataclasses.fields(d)}


def _derived_rows(derived: dict[str, Any]) -> list[str]:
    rows = []
    for name, v in derived.items():
        if name == "mu":
            rows += [f"| `mu{k + 1}` | {fmt(x)} | {MU_UNITS[k]} |" for k, x in enumerate(np.asarray(v).reshape(-1))]
        else:
            rows.append(f"| `{name}` | {fmt(v)} | {DERIVED_UNITS[name]} |")
    return rows


def parameters_markdown(params: ParameterSet) -> str:
    """The parameters (value, unit, origin, source) and the derived values (value, unit) as Markdown."""
    rows = ["# Parameters", "", "| name | value | unit | origin | source / reason |", "|---|---|---|---|---|"]
    for name, inf in params.info().items():
        src = str(inf.source).replace("|", "/")
        rows.append(f"| `{name}` | {fmt(getattr(params, name))} | {inf.unit} | {inf.origin} | {src} |")
    derived = derived_values(params)
    if derived:
        rows += ["", "## Derived values", "", "| name | value | unit |", "|---|---|---|"]
        rows += _derived_rows(derived)
    return "\n".join(rows) + "\n"


def parameters_json(params: ParameterSet) -> str:
    """``{"parameters": {name: {value, unit, origin, source}}, "derived": {name: value}}`` as JSON text."""
    out = {
        "parameters": {
            n: {"value": getattr(params, n), "unit": i.unit, "origin": i.origin, "source": i.source}
            for n, i in params.info().items()
        },
        "derived": derived_values(params),
    }
    return json.dumps(to_jsonable(out), indent=2, allow_nan=False)


def log_parameters(out, params: ParameterSet) -> None:
    """``info/parameters`` (Markdown) and ``info/parameters_json`` below ``out`` (a :class:`Stream`)."""
    out.text("info/parameters", parameters_markdown(params))
    out.text("info/parameters_json", parameters_json(params), markdown=False)
