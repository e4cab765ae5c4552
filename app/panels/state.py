"""Dashboard state as a parameter file: the CLI's ``--params`` format plus a ``[dashboard]`` table.

The file is a flat TOML (or JSON) table of the active study's parameters,
readable as it is by ``maglev lift frc --params FILE`` or ``maglev guideway
sim --params FILE`` (the library skips the ``[dashboard]`` table), followed
by the dashboard's own settings: which study, the numerics, the gains, the
scenario. ``maglev dashboard --params FILE`` opens on it, and the "Import
state" button reads it back.
"""

from __future__ import annotations

import json
import tomllib
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from maglev.errors import ParameterError
from maglev.models.guideway import GuidewayParams
from maglev.models.lift import LiftParams
from maglev.parameters import with_overrides


@dataclass
class DashboardState:
    """What a state file holds: the study, its parameters and the dashboard settings."""

    study: str  #: "A" or "B"
    params: LiftParams | GuidewayParams
    settings: dict[str, Any] = field(default_factory=dict)


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float, np.floating, np.integer)):
        return repr(float(v))
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return json.dumps(str(v))  # a TOML basic string is a JSON string


def to_toml(state: DashboardState) -> str:
    """The state as TOML: the parameters flat (the CLI's ``--params``), then ``[dashboard]``."""
    cli = "maglev lift frc" if state.study == "A" else "maglev guideway sim"
    lines = [
        f"# Maglev Studio dashboard state (study {state.study}).",
        f"# Open it with `maglev dashboard --params FILE`; `{cli} --params FILE` reads the parameters.",
        "",
    ]
    lines += [f"{name} = {_toml_value(v)}" for name, v in state.params.as_dict().items()]
    lines += ["", "[dashboard]", f"study = {_toml_value(state.study)}"]
    lines += [f"{k} = {_toml_value(v)}" for k, v in state.settings.items()]
    return "\n".join(lines) + "\n"


def parse(text: str, *, json_format: bool = False) -> DashboardState:
    """Read a state (or a plain ``--params``) file's text; bad content raises :class:`ParameterError`."""
    try:
        data = json.loads(text) if json_format else tomllib.loads(text)
    except (json.JSONDecodeError, tomllib.TOMLDecodeError) as exc:
        raise ParameterError(f"cannot read the state file: {exc}") from None
    if not isinstance(data, dict):
        raise ParameterError("a state file must hold a table of name = value")
    settings = data.pop("dashboard", {}) or {}
    if not isinstance(settings, dict):
        raise ParameterError("[dashboard] must be a table")
    if len(data) == 1 and isinstance(next(iter(data.values())), dict):
        data = next(iter(data.values()))
    study = str(settings.get("study") or _guess_study(data))
    if study not in ("A", "B"):
        raise ParameterError(f"study must be 'A' or 'B', got {study!r}")
    base = LiftParams() if study == "A" else GuidewayParams()
    return DashboardState(study, with_overrides(base, data), {k: v for k, v in settings.items() if k != "study"})


def read(path: str) -> DashboardState:
    """Read a state file from disk (TOML, or JSON by its ``.json`` suffix)."""
    try:
        with open(path, encoding="utf-8") as fh:
            text = fh.read()
    except OSError as exc:
        raise ParameterError(f"cannot open the state file {path!r}: {exc.strerror}") from None
    return parse(text, json_format=str(path).lower().endswith(".json"))


def _guess_study(data: dict) -> str:
    names = set(data)
    if names <= set(LiftParams.info()):
        return "A"
    if names <= set(GuidewayParams.info()):
        return "B"
    raise ParameterError('cannot tell the study from the parameter names: add [dashboard] study = "A" or "B"')
