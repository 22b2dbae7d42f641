"""The demo's side-by-side summary: which second method runs, and what the printed numbers say."""

import os
import sys

import pytest

from conftest import REPO

sys.path.insert(0, os.path.join(REPO, "scripts"))
import demo  # noqa: E402


def test_the_second_method_is_lspiv_beside_a_network_and_mfraft_beside_lspiv():
    assert demo.comparison_method("MF-RAFT", "auto") == "LSPIV"
    assert demo.comparison_method("DIS", "auto") == "LSPIV"
    assert demo.comparison_method("LSPIV", "auto") == "MF-RAFT"
    assert demo.comparison_method("MF-RAFT", "none") is None
    assert demo.comparison_method("MF-RAFT", "Farneback") == "Farneback"
    with pytest.raises(SystemExit, match="is the --method itself"):
        demo.comparison_method("LSPIV", "LSPIV")


def test_discharge_row_flags_an_interval_over_alpha_alone(tmp_path):
    table = tmp_path / "discharge.csv"
    table.write_text('section_id,discharge,discharge_low,discharge_high,interval\n'
                     '1,3.666,3.469,3.860,"5-95 % interval ... over alpha uniform in 0.8-0.9; alpha only: no '
                     'speed_std"\n')
    assert demo.discharge_row(str(table)) == {"discharge": 3.666, "discharge_low": 3.469, "discharge_high": 3.86,
                                              "alpha_only": True}
    assert demo.discharge_row(str(tmp_path / "missing.csv")) is None


def test_summary_prints_both_methods_and_the_discharge_error_against_the_truth(tmp_path, capsys):
    files = {k: str(tmp_path / f"{k}.x") for k in ("velocity", "report", "discharge_report")}
    field = {"count": "25", "epe_phys_mean_ms": "0.072", "epe_phys_std_ms": "0.035", "aae_mean_deg": "4.3",
             "mape_pct": "11.5", "rmse_speed_ms": "0.066"}
    columns = [{"method": "MF-RAFT", "files": files, "field": field, "truth": {"COUNT": 100, "EPE_MEAN": 0.075},
                "discharge": {"discharge": 3.666, "discharge_low": 3.469, "discharge_high": 3.86,
                              "alpha_only": True}},
               {"method": "LSPIV", "files": files, "field": {}, "truth": {},
                "discharge": {"discharge": 3.238, "discharge_low": 2.891, "discharge_high": 3.6,
                              "alpha_only": False}}]
    meta = {"preset": "moderate", "seed": 2026, "flow": {"mean_speed": 0.51}, "true_discharge": 3.256}
    demo.print_summary(columns, meta, files, str(tmp_path / "p.qgz"))
    out = capsys.readouterr().out
    header = next(line for line in out.splitlines() if "MF-RAFT" in line and "LSPIV" in line)
    assert header.index("MF-RAFT") < header.index("LSPIV")
    # (3.666 / 3.256 - 1) = +12.6 %, (3.238 / 3.256 - 1) = -0.6 %
    error = next(line for line in out.splitlines() if line.strip().startswith("error"))
    assert "+12.6 %" in error and "-0.6 %" in error
    assert "0.072 +/- 0.035" in out and "n/a" in out  # the second method's missing field table says so
    assert "MF-RAFT: the interval covers the alpha range only" in out
    assert "LSPIV: the interval covers" not in out
