"""The dashboard's exports are the library's single forms: the same bytes as the CLI writes."""

from __future__ import annotations

import viser

from app.panels.lift import LiftPanel
from maglev.cli import main as cli_main


def test_dashboard_lift_csv_is_byte_identical_to_the_cli(tmp_path):
    server = viser.ViserServer(host="127.0.0.1", port=0)
    try:
        sent = []
        panel = LiftPanel(server.gui, server.gui.add_folder("plots"), send_file=lambda n, d: sent.append((n, d)))
        panel.controls.set_values(kp=1500.0, kd=40.0, C_L=0.0, A0=5000.0)
        assert panel.curve.worker.wait_idle(60)
        name, data = panel.export_as("CSV")
        panel.close()
    finally:
        server.stop()
    out = tmp_path / "cli.csv"
    rc = cli_main(
        ["lift", "frc", "--set", "kp=1500", "--set", "kd=40", "--set", "C_L=0", "--set", "A0=5000", "--csv", str(out)]
    )
    assert rc == 0 and name == "lift_curve.csv"
    assert data == out.read_bytes()
