"""Every ``maglev ... --plot FILE`` command draws its result: a PNG that is not blank, with axes a reader can
read (at least three labelled ticks on each axis, no "-0", no label cut off at the picture's edge).

The commands are found by walking the CLI's parser, so a new command with ``--plot`` and no case here fails
:func:`test_every_plot_command_has_a_case`. Each case runs the command in-process on small inputs; the
figure the command saved is kept (``maglev.figures.save`` wrapped) and drawn again to read its axes.
"""

from __future__ import annotations

import argparse
import io
import re

import numpy as np
import pytest

from maglev import figures
from maglev.cli import build_parser, main

A5 = ["--set", "A0=5000"]
FAST_A = [*A5, "--harmonics", "3", "--fmin", "0.5", "--fmax", "3", "--no-h-check"]
GRID3 = ["--grid", "kp=1000,1500,2000", "--grid", "kd=20,40,70"]
slow = pytest.mark.slow

#: command -> (arguments, allowed exit codes, marks); ``{tmp}`` is the test's directory
CASES = {
    "lift frc": ([*FAST_A], {0}, ()),
    "lift sweep": ([*A5, "--param", "kd", "--from", "30", "--to", "60", "--harmonics", "3", "--no-h-check"], {0},
                   ()),
    "lift timesim": ([*A5, "--f", "1.0", "--periods", "5"], {0}, ()),
    "lift margins": ([], {0}, (slow,)),
    "lift locus": (["--over", "kd", "--points", "50"], {0}, ()),
    "lift robust": (["--vary", "m_c=4000:13000", "--samples", "8", "--serial"], {0}, ()),
    "lift boundary": (["--kind", "equilibrium", "--param", "kp", "--vary", "kd", "--vmin", "5", "--vmax", "120"],
                      {0}, (slow,)),
    "lift record": ([*FAST_A, "--f", "1.0", "--out", "{tmp}/lift.rrd"], {0}, ()),
    "guideway margins": ([], {0}, (slow,)),
    "guideway locus": (["--over", "rho", "--gain", "K1", "--points", "50"], {0}, ()),
    "guideway step-info": (["--gain", "K"], {0}, ()),
    "guideway robust": (["--vary", "m_e=500:700", "--samples", "8", "--serial"], {0}, ()),
    "guideway sim": (["--t-end", "1.0"], {0}, ()),
    "guideway sweep": (["--index", "3", "--from", "-9000", "--to", "900", "--n", "12", "--t-end", "1.0"], {0}, ()),
    "guideway record": (["--t-end", "1.0", "--out", "{tmp}/guideway.rrd"], {0}, ()),
    "coupled frc": ([*A5, "--harmonics", "3", "--fmin", "0.5", "--fmax", "3"], {0}, (slow,)),
    "coupled sweep": ([*A5, "--param", "kd", "--from", "30", "--to", "60", "--harmonics", "3"], {0}, (slow,)),
    "coupled timesim": ([*A5, "--f", "1.0", "--periods", "5"], {0}, ()),
    "coupled travel": (["--v", "300", "--set", "n_spans=2"], {0}, ()),
    "coupled speeds": (["--from", "100", "--to", "400", "--n", "4", "--set", "n_spans=2"], {0}, ()),
    "coupled margins": ([], {0}, (slow,)),
    "coupled locus": (["--points", "50"], {0}, ()),
    "coupled robust": (["--vary", "m_c=4000:13000", "--samples", "8", "--serial"], {0}, ()),
    "coupled boundary": (["--kind", "equilibrium", "--param", "kp", "--vary", "kd", "--vmin", "5", "--vmax",
                          "120"], {0}, (slow,)),
    "coupled record": (["--v", "300", "--set", "n_spans=2", "--out", "{tmp}/coupled.rrd"], {0}, ()),
    "ride run": (["--set", "guideway=rigid"], {0}, ()),
    "ride speeds": (["--set", "guideway=rigid", "--from", "100", "--to", "400", "--n", "4"], {0}, ()),
    "vehicle periodic": (["--f", "1"], {0}, ()),
    "vehicle frc": (["--fmin", "0.5", "--fmax", "3", "--n", "30"], {0}, ()),
    "vehicle travel": (["--v", "150", "--set", "n_spans=2"], {0}, ()),
    "vehicle ride": (["--v", "300"], {0}, ()),
    "vehicle speeds": (["--from", "100", "--to", "400", "--n", "4"], {0}, (slow,)),
    "duffing frc": ([], {0}, ()),
    "duffing boundary": (["--vary", "F", "--vmin", "0.005", "--vmax", "0.3"], {0}, ()),
    "map lift": ([*GRID3, *FAST_A[:-1], "--out", "{tmp}/lift.zarr", "--workers", "1"], {0}, (slow,)),
    "map guideway": (["--grid", "m_e=500,600,700", "--grid", "m_b=900,1100,1300", "--t-end", "1", "--out",
                      "{tmp}/guideway.zarr", "--workers", "1"], {0}, (slow,)),
    "map coupled": ([*GRID3, *A5, "--harmonics", "3", "--fmin", "0.5", "--fmax", "3", "--out", "{tmp}/c.zarr",
                     "--workers", "1"], {0}, (slow,)),
    "map coupled-travel": ([*GRID3, "--set", "n_spans=2", "--out", "{tmp}/ct.zarr", "--workers", "1"], {0},
                           (slow,)),
    "map ride": (["--grid", "kp=1500,2250,3000", "--grid", "v_kmh=200,300,400", "--set", "guideway=rigid",
                  "--out", "{tmp}/ride.zarr", "--workers", "1"], {0}, (slow,)),
    "map vehicle": (["--grid", "kp=1500,2250,3000", "--grid", "v_kmh=200,300,400", "--out", "{tmp}/v.zarr",
                     "--workers", "1"], {0}, (slow,)),
    "map show": ([], {0}, (slow,)),  # the store of a three-by-three lift map, made first
}


def plot_commands() -> list[str]:
    """Every command of the CLI that takes ``--plot``."""
    found = []

    def walk(parser, path):
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for name, sub in action.choices.items():
                    walk(sub, [*path, name])
            elif action.dest == "plot_path":
                found.append(" ".join(path))

    walk(build_parser(), [])
    return found


def test_every_plot_command_has_a_case():
    assert set(plot_commands()) == set(CASES)


MINUS_ZERO = re.compile(r"^[-\u2212]0(\.0*)?$")


def axis_defects(figure) -> list[str]:
    """What a reader could not read on the figure's axes, one sentence each (colour bars aside)."""
    from maglev.figures.chart import drawn

    mpl = drawn(figure)
    mpl.canvas.draw()
    renderer = mpl.canvas.get_renderer()
    box = mpl.bbox
    out = []
    charts = [ax for ax in mpl.axes if not hasattr(ax, "_colorbar")]
    for chart, ax in zip(figure.charts, charts, strict=True):
        for side, axis, limits in (("x", ax.xaxis, ax.get_xlim()), ("y", ax.yaxis, ax.get_ylim())):
            lo, hi = sorted(limits)
            labels = [t for t, v in zip(axis.get_ticklabels(), axis.get_ticklocs(), strict=True)
                      if lo - 1e-9 * abs(hi - lo) <= v <= hi + 1e-9 * abs(hi - lo) and t.get_text()]
            texts = [t.get_text() for t in labels]
            if len(labels) < 3:
                out.append(f"{chart.title!r}: {side} axis has {len(labels)} labelled ticks {texts}")
            if any(MINUS_ZERO.match(t) for t in texts):
                out.append(f"{chart.title!r}: {side} axis labels a tick -0 ({texts})")
            for t in [*labels, axis.label]:
                e = t.get_window_extent(renderer)
                if t.get_text() and (e.x0 < box.x0 - 1 or e.x1 > box.x1 + 1 or e.y0 < box.y0 - 1
                                     or e.y1 > box.y1 + 1):
                    out.append(f"{chart.title!r}: {side} label {t.get_text()!r} cut off at the picture's edge")
    return out


def ink(png: bytes, figure) -> tuple[float, int]:
    """The share of the picture that is not white, and how many pixels show the data: a line's own colour,
    or a heatmap's colours."""
    from PIL import Image

    img = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=int)
    dark = float((img.min(axis=2) < 230).mean())
    colours = {ln.color for chart in figure.charts for ln in chart.lines}
    data = 0
    for c in colours:
        rgb = np.array([int(c[k:k + 2], 16) for k in (1, 3, 5)])
        data += int((np.abs(img - rgb).sum(axis=2) < 60).sum())
    if any(chart.heatmap is not None for chart in figure.charts):
        data += int(((img.max(axis=2) - img.min(axis=2)) > 60).sum())
    return dark, data


def _map_store(tmp_path) -> str:
    store = tmp_path / "show.zarr"
    assert main(["map", "lift", *GRID3, *FAST_A[:-1], "--out", str(store), "--workers", "1"]) == 0
    return str(store)


@pytest.mark.parametrize("command", [pytest.param(c, marks=CASES[c][2]) for c in CASES])
def test_the_plot_is_drawn_with_readable_axes(command, tmp_path, monkeypatch, capsys):
    args, codes, _ = CASES[command]
    argv = [*command.split(), *(a.replace("{tmp}", str(tmp_path)) for a in args)]
    if command == "map show":
        argv.insert(2, _map_store(tmp_path))
    saved = []
    save = figures.save
    monkeypatch.setattr(figures, "save", lambda fig, path, **kw: saved.append(fig) or save(fig, path, **kw))
    png = tmp_path / "figure.png"
    code = main([*argv, "--plot", str(png)])
    err = capsys.readouterr().err
    assert code in codes, err
    assert "figure written" in err and len(saved) == 1
    dark, data = ink(png.read_bytes(), saved[0])
    assert 0.01 < dark < 0.9 and data > 200, (dark, data)  # drawn: text and axes, and the data in their colours
    assert not axis_defects(saved[0])
