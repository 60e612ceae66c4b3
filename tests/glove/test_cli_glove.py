"""``mantra glove calibrate|evaluate``."""

import json

import numpy as np
import pytest

from mantra.cli.main import main
from mantra.glove.calibration import TwoPoseCalibration


def run(args, capsys):
    code = 0
    try:
        main(args)
    except SystemExit as exc:
        code = exc.code or 0
    out = capsys.readouterr()
    return code, out.out, out.err


def test_evaluate_writes_report_and_figures(tmp_path, capsys):
    rec = tmp_path / "bench.csv"
    code, out, err = run(["glove", "evaluate", "--out", str(tmp_path / "ev"), "--no-hand",
                          "--save-recording", str(rec)], capsys)
    assert code == 0, err
    for f in ("report.md", "report.json", "trajectory.png", "bland_altman.png",
              "angle_vs_estimate.png", "error_by_range.png"):
        assert (tmp_path / "ev" / f).stat().st_size > 0, f
    js = json.loads((tmp_path / "ev" / "report.json").read_text())
    assert js["data"]["n"] == 6864 and "provenance" in js
    raw, cal = js["raw"]["agreement"], js["calibrated_held_out"]["agreement"]
    assert abs(cal["bias"]) < abs(raw["bias"]) and cal["max_abs_loa"] < raw["max_abs_loa"]
    # the recording written above replays through --csv
    code, out, err = run(["glove", "evaluate", "--out", str(tmp_path / "ev2"), "--no-hand",
                          "--csv", str(rec)], capsys)
    assert code == 0, err
    assert json.loads(out.splitlines()[0])["n"] == 6864


def test_evaluate_csv_missing_columns_is_one_line_error(tmp_path, capsys):
    p = tmp_path / "x.csv"
    p.write_text("t,seq,voltage\n0,0,1.0\n")
    code, out, err = run(["glove", "evaluate", "--out", str(tmp_path / "o"), "--no-hand",
                          "--csv", str(p)], capsys)
    assert code == 2 and "angle" in err and "Traceback" not in err


def test_calibrate_sim_writes_a_loadable_file(tmp_path, capsys):
    out = tmp_path / "cal.npz"
    code, stdout, err = run(["glove", "calibrate", "--sim", "--out", str(out)], capsys)
    assert code == 0, err
    cal = TwoPoseCalibration.load(out)
    assert np.all(cal.v_closed_ > cal.v_open_) and "thumb" in stdout


def test_calibrate_from_csv_with_coinciding_poses_fails(tmp_path, capsys):
    head = "t,seq,little,ring,middle,index,thumb\n"
    rows = "".join(f"{i / 100},{i},1.0,1.0,1.0,1.0,1.0\n" for i in range(20))
    (tmp_path / "o.csv").write_text(head + rows)
    (tmp_path / "c.csv").write_text(head + rows)
    code, _, err = run(["glove", "calibrate", "--open-csv", str(tmp_path / "o.csv"),
                        "--closed-csv", str(tmp_path / "c.csv"), "--out",
                        str(tmp_path / "cal.npz")], capsys)
    assert code == 2 and "coincide" in err


def test_calibrate_needs_one_source(tmp_path, capsys):
    code, _, err = run(["glove", "calibrate", "--out", str(tmp_path / "c.npz")], capsys)
    assert code == 2 and "exactly one glove source" in err


@pytest.mark.sim
def test_evaluate_writes_the_hand_feedback_picture(tmp_path, capsys):
    pytest.importorskip("pybullet")
    code, _, err = run(["glove", "evaluate", "--out", str(tmp_path), "--targets", "synergy"],
                       capsys)
    assert code == 0, err
    assert (tmp_path / "hand_feedback.png").stat().st_size > 10_000
    js = json.loads((tmp_path / "report.json").read_text())
    assert js["hand_feedback"]["targets"] == "synergy"
    assert js["hand_feedback"]["rmse_deg"] < 10.0
