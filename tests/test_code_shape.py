"""The house rules that keep rooms small: no function in maglev/ or app/ over 80 lines, no module over 500."""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MAX_FUNCTION_LINES = 80
MAX_MODULE_LINES = 500


def _sources():
    for top in ("maglev", "app"):
        yield from sorted((ROOT / top).rglob("*.py"))


def test_no_function_over_80_lines():
    long = []
    for path in _sources():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                n = node.end_lineno - node.lineno + 1
                if n > MAX_FUNCTION_LINES:
                    long.append(f"{path.relative_to(ROOT)}:{node.lineno} {node.name} ({n} lines)")
    assert not long, "split these functions: " + "; ".join(long)


def test_no_module_over_500_lines():
    big = [f"{p.relative_to(ROOT)} ({n} lines)" for p in _sources()
           if (n := len(p.read_text(encoding="utf-8").splitlines())) > MAX_MODULE_LINES]
    assert not big, "split these modules: " + "; ".join(big)


def test_the_library_never_imports_the_dashboard():
    # `maglev dashboard` (maglev/cli/dashboard.py) is the one front end that starts the GUI, importing it lazily
    front_end = ROOT / "maglev" / "cli" / "dashboard.py"
    offenders = []
    for path in (ROOT / "maglev").rglob("*.py"):
        if path == front_end:
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else (
                [node.module or ""] if isinstance(node, ast.ImportFrom) and node.level == 0 else [])
            if any(n == "app" or n.startswith(("app.", "viser")) for n in names):
                offenders.append(str(path.relative_to(ROOT)))
    assert not offenders, f"maglev/ must not import app/ or viser: {sorted(set(offenders))}"
