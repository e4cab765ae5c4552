"""docs/parameters.md is generated from the code and must be current."""

from __future__ import annotations

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_parameter_docs_are_current():
    spec = importlib.util.spec_from_file_location("gen_parameter_docs", ROOT / "scripts" / "gen_parameter_docs.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    text = (ROOT / "docs" / "parameters.md").read_text(encoding="utf-8")
    assert text == mod.render(), "docs/parameters.md is stale: run python scripts/gen_parameter_docs.py"
    # every parameter row names an origin
    for line in text.splitlines():
        if line.startswith("| `") and line.count("|") == 6:
            origin = line.split("|")[4].strip()
            assert origin in ("paper", "derived", "assumed", "physical constant", "convention"), line
