"""The sensorisation accuracy evaluation of thesis section 5.4.1.1 (Table 5.1, Fig. 5.7).

:func:`evaluate_bench` maps bench voltages to raw angles (eq. 5.24), calibrates them
(eq. 5.25) and reports agreement with the commanded motor angle:

- ``raw``: eq. 5.24 with ``V_min``/``V_max`` from the two-pose calibration (the finger held
  at 0 and at 90 deg) or, with ``raw_range="spec"``, from the circuit specification;
- ``calibrated``: eq. 5.25 fitted on the whole recording and scored on it, as in the
  thesis ("estimated using the dataset depicted in Fig. 5.7");
- ``calibrated_held_out``: our variant, leave-one-flexion-out: each flexion is scored
  with the line fitted on the other nine, so the score is not measured on the fit's data.

Each gets Bland-Altman agreement, error by angle range and the ICC over the flexions.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from mantra.errors import ValidationError
from mantra.glove.calibration import LinearCalibration
from mantra.glove.mapping import raw_angle
from mantra.glove.stats import bland_altman, error_by_range, repeatability_icc

#: the thesis' Table 5.1 (degrees), for the report's comparison column
THESIS_TABLE_5_1: dict[str, Any] = {
    "raw": {"bias": -1.85, "sd": 2.45, "loa_low": -6.75, "loa_high": 3.05},
    "calibrated": {"bias": 0.31, "sd": 2.54, "loa_low": -4.67, "loa_high": 5.30},
    "icc": 0.986,
}


@dataclass
class BenchData:
    """What the evaluation needs of a bench run (simulated or recorded).

    Attributes
    ----------
    angle : array of shape (n,)
        Commanded (ground-truth) angle (deg).
    voltage : array of shape (n,)
    flexion : array of shape (n,) of int
    t : array of shape (n,)
    v_min, v_max : float
        ``V_min``, ``V_max`` of eq. 5.24.
    source : str
        Where the data came from (for the report).
    """

    angle: np.ndarray
    voltage: np.ndarray
    flexion: np.ndarray
    t: np.ndarray
    v_min: float
    v_max: float
    source: str
    angle_range: float = 90.0

    def __post_init__(self) -> None:
        import math

        if not (math.isfinite(self.v_min) and math.isfinite(self.v_max)
                and self.v_min < self.v_max):
            raise ValidationError(
                f"V_min of eq. 5.24 must be below V_max (the voltages of the open and the "
                f"closed finger); got V_min = {self.v_min:g}, V_max = {self.v_max:g} "
                f"({self.source}); swap --v-min and --v-max, or leave them out to take them "
                "from the recording's lowest and highest angle")


def flexions_from_angle(angle: np.ndarray, frac: float = 0.5) -> np.ndarray:
    """Label the repetitions of a recording ``(n,)``: flexion ``k`` starts at the lowest
    point between the ``k``-th and the ``(k+1)``-th rise through ``frac`` of the range."""
    a = np.asarray(angle, dtype=float)
    thr = a.min() + frac * (a.max() - a.min())
    above = a >= thr
    rises = np.flatnonzero(~above[:-1] & above[1:]) + 1
    if above[0]:
        rises = np.concatenate([[0], rises])
    lab = np.zeros(a.size, dtype=int)
    for r0, r1 in zip(rises[:-1], rises[1:], strict=True):
        lab[r0 + int(np.argmin(a[r0:r1])):] += 1
    return lab


def bench_data_from_recording(rec: Any, raw_range: str = "two_pose") -> BenchData:
    """From a :class:`~mantra.glove.bench.BenchRecording`."""
    if raw_range == "spec":
        v_min, v_max = rec.v_spec
    elif raw_range == "two_pose":
        v_min, v_max = float(np.mean(rec.open_readings)), float(np.mean(rec.closed_readings))
    else:
        raise ValidationError(f"raw_range must be 'two_pose' or 'spec'; got {raw_range!r}")
    return BenchData(rec.angle, rec.voltage, rec.flexion, rec.t, float(v_min), float(v_max),
                     f"simulated bench (seed {rec.meta.get('seed')}, sensor unit R_flat "
                     f"{rec.meta.get('r_flat_unit', float('nan')) / 1e3:.2f} kOhm)",
                     float(rec.meta.get("max_angle", 90.0)))


def add_other_raw_range(result: dict[str, Any], rec: Any, raw_range: str,
                        tolerance: float = 0.1) -> dict[str, Any]:
    """Put the raw mapping (eq. 5.24) of the simulated recording ``rec`` with its *other*
    voltage range beside ``result`` (evaluated with ``raw_range``), as
    ``result["raw_other_range"]``: the two-pose range (the voltages measured at 0 and 90
    deg) against the circuit specification's (``spec``), whose raw bias is what the
    thesis' calibration (eq. 5.25) corrects. Only the raw row: the mapping and its
    agreement as :func:`evaluate_bench` computes them (same ``tolerance``). Returns
    ``result``."""
    import warnings

    from mantra.glove.mapping import GloveRangeWarning

    other = "spec" if raw_range == "two_pose" else "two_pose"
    d = bench_data_from_recording(rec, other)
    with warnings.catch_warnings():  # readings outside that range are the point of the row
        warnings.simplefilter("ignore", GloveRangeWarning)
        theta = raw_angle(d.voltage, d.v_min, d.v_max, d.angle_range, tolerance=tolerance,
                          on_out_of_range="warn")  # eq. 5.24, clipped as evaluate_bench does
    result["raw_other_range"] = {
        "raw_range": other, "v_min": d.v_min, "v_max": d.v_max,
        "agreement": bland_altman(theta, np.asarray(d.angle, float)).to_dict()}
    return result


def bench_data_from_csv(path: str | Path, v_min: float | None = None,
                        v_max: float | None = None) -> BenchData:
    """From a recorded CSV with columns ``t, seq, angle, voltage`` (``flexion`` optional).

    Without ``v_min``/``v_max`` they are the mean voltages at the recording's lowest and
    highest commanded angle (the two poses the motor holds).
    """
    from mantra.glove.stream import CSVSource

    try:
        with open(path) as fh:
            header = [h.strip() for h in fh.readline().split(",")]
    except OSError as exc:
        raise ValidationError(f"cannot read glove recording {str(path)!r}: {exc}") from None
    truth_cols = ("angle", "flexion") if "flexion" in header else ("angle",)
    src = CSVSource(path, channels=("voltage",), truth_columns=truth_cols)
    angle, voltage, t = src.column("angle"), src.column("voltage"), src.column("t")
    if len(angle) < 20:
        raise ValidationError(f"glove recording {str(path)!r} has {len(angle)} rows; an "
                              f"evaluation needs a whole recording (>= 20 rows)")
    flex = (src.column("flexion").astype(int) if "flexion" in truth_cols
            else flexions_from_angle(angle))
    lo, hi = angle.min(), angle.max()
    if v_min is None or v_max is None:
        v_min = float(voltage[angle <= lo + 1e-9].mean()) if v_min is None else v_min
        v_max = float(voltage[angle >= hi - 1e-9].mean()) if v_max is None else v_max
    return BenchData(angle, voltage, flex, t, float(v_min), float(v_max),
                     f"recording {Path(path).name}", float(hi - lo) if hi > lo else 90.0)


def _block(est: np.ndarray, truth: np.ndarray, flexion: np.ndarray) -> dict[str, Any]:
    out: dict[str, Any] = {"agreement": bland_altman(est, truth).to_dict(),
                           "by_range": error_by_range(est, truth)}
    try:
        out["icc"] = repeatability_icc(est, truth, flexion)
    except ValidationError as exc:
        out["icc"] = {"icc": None, "reason": str(exc)}
    return out


def evaluate_bench(data: BenchData, tolerance: float = 0.1) -> dict[str, Any]:
    """Agreement of the raw and calibrated mappings with the ground truth.

    Returns
    -------
    dict
        ``{"raw", "calibrated", "calibrated_held_out"}`` blocks (agreement, by_range, icc),
        ``"calibration"`` (alpha_a, alpha_b), ``"data"`` (n, source, V range), and
        ``"series"`` (the arrays, for the plots; not JSON).
    """
    truth = np.asarray(data.angle, float)
    flex = np.asarray(data.flexion)
    theta_raw = raw_angle(data.voltage, data.v_min, data.v_max, data.angle_range,
                          tolerance=tolerance, on_out_of_range="warn")  # eq. 5.24
    cal = LinearCalibration().fit(theta_raw, truth)  # eq. 5.25, the thesis' in-sample fit
    theta_cal = cal.predict(theta_raw)
    held = np.empty_like(theta_cal)
    reps = np.unique(flex)
    for k in reps:  # leave one flexion out
        m = flex == k
        if reps.size > 1:
            held[m] = LinearCalibration().fit(theta_raw[~m], truth[~m]).predict(theta_raw[m])
        else:
            held[m] = theta_cal[m]
    return {
        "data": {"n": int(truth.size), "n_flexions": int(reps.size), "source": data.source,
                 "v_min": data.v_min, "v_max": data.v_max, "angle_range": data.angle_range},
        "calibration": {"alpha_a": float(cal.coef_[0]), "alpha_b": float(cal.intercept_[0]),
                        "residual_sd": float(cal.residual_sd_[0])},
        "raw": _block(theta_raw, truth, flex),
        "calibrated": _block(theta_cal, truth, flex),
        "calibrated_held_out": _block(held, truth, flex),
        "series": {"t": np.asarray(data.t, float), "truth": truth, "raw": theta_raw,
                   "calibrated": theta_cal, "held_out": held, "flexion": flex},
    }


def provenance() -> dict[str, Any]:
    """mantra version, git commit and dirty flag of the code that produced a result: the
    campaigns' rule (:func:`mantra.provenance.current_code_provenance`), so a results
    README or an untracked file beside the code does not make it "dirty"; ``code_id`` adds
    a hash of the uncommitted code changes."""
    import mantra
    from mantra.provenance import current_code_provenance

    code = current_code_provenance()
    return {"mantra": mantra.__version__, "commit": code.commit, "dirty": code.dirty,
            "code_id": code.id}


_LABELS = {"raw": "Raw (eq. 5.24)", "calibrated": "Calibrated (eq. 5.25, in-sample: thesis)",
           "calibrated_held_out": "Calibrated (eq. 5.25, leave-one-flexion-out)"}


def report_markdown(result: dict[str, Any]) -> str:
    """Table 5.1 and the rest of the accuracy report as Markdown."""
    d = result["data"]
    lines = ["# Glove sensorisation accuracy (thesis section 5.4.1, Table 5.1)", "",
             f"Data: {d['source']}; {d['n']} readings over {d['n_flexions']} flexions; "
             f"eq. 5.24 range V_min = {d['v_min']:.4f} V, V_max = {d['v_max']:.4f} V "
             f"over {d['angle_range']:g} deg.", "",
             "Differences are estimate - ground truth (deg). 95% limits of agreement = "
             "bias +- 1.96 SD (Bland-Altman). The ICC is ICC(A,1) over the repeated flexions "
             "(targets: 1-deg angle bins per direction); it is reported beside the limits "
             "of agreement because a near-perfect ICC is compatible with errors of several "
             "degrees.", "",
             "| Angular mapping | Bias | SD of differences | 95% limits of agreement | "
             "MAE | ICC (95% CI) |", "|---|---|---|---|---|---|"]
    if d["source"].startswith("simulated bench"):
        lines[4:4] = ["Ground truth is the angle the simulated bench commands: the simulation "
                      "has no independent angle measurement, as a real bench's encoder or "
                      "camera would be.", ""]
    for key, label in _LABELS.items():
        a, icc = result[key]["agreement"], result[key]["icc"]
        icc_s = (f"{icc['icc']:.4f} ({icc['ci95'][0]:.4f}-{icc['ci95'][1]:.4f})"
                 if icc.get("icc") is not None else "n/a")
        lines.append(f"| {label} | {a['bias']:.2f} | {a['sd']:.2f} | {a['loa_low']:.2f} to "
                     f"{a['loa_high']:.2f} | {a['mae']:.2f} | {icc_s} |")
    if "raw_other_range" in result:
        o = result["raw_other_range"]
        a = o["agreement"]
        what = ("the circuit specification's" if o["raw_range"] == "spec"
                else "the two poses' measured")
        lines.append(f"| Raw (eq. 5.24), {what} range V_min = {o['v_min']:.4f} V, V_max = "
                     f"{o['v_max']:.4f} V | {a['bias']:.2f} | {a['sd']:.2f} | "
                     f"{a['loa_low']:.2f} to {a['loa_high']:.2f} | {a['mae']:.2f} | n/a |")
    t = THESIS_TABLE_5_1
    lines += ["", "Thesis Table 5.1 for comparison: raw bias "
              f"{t['raw']['bias']}, SD {t['raw']['sd']}, LoA {t['raw']['loa_low']} to "
              f"{t['raw']['loa_high']}; calibrated bias {t['calibrated']['bias']}, SD "
              f"{t['calibrated']['sd']}, LoA {t['calibrated']['loa_low']} to "
              f"{t['calibrated']['loa_high']}; ICC {t['icc']}.", ""]
    c = result["calibration"]
    lines += [f"Eq. 5.25 fit: theta_calibrated = {c['alpha_a']:.4f} theta_raw + "
              f"{c['alpha_b']:.3f} (residual SD {c['residual_sd']:.2f} deg).", "",
              "## Error by angle range", "",
              "| Range (deg) | n | Raw bias | Raw SD | Raw MAE | Calibrated bias | "
              "Calibrated SD | Calibrated MAE |", "|---|---|---|---|---|---|---|---|"]
    for r, c2 in zip(result["raw"]["by_range"], result["calibrated"]["by_range"], strict=True):
        lines.append(f"| {r['low']:g}-{r['high']:g} | {r['n']} | {r['bias']:.2f} | "
                     f"{r['sd']:.2f} | {r['mae']:.2f} | {c2['bias']:.2f} | {c2['sd']:.2f} | "
                     f"{c2['mae']:.2f} |")
    lines.append("")
    for key, name in (("raw", "raw"), ("calibrated", "calibrated")):
        ser = result.get("series")
        if ser is None:
            continue
        tr, d = ser["truth"], ser[key] - ser["truth"]
        hi = tr > 80.0
        if hi.any() and (~hi).any():
            a_hi, a_lo = float(np.abs(d[hi]).mean()), float(np.abs(d[~hi]).mean())
            lines.append(f"- {name}: mean |error| above 80 deg {a_hi:.2f} vs {a_lo:.2f} at or "
                         f"below ({'larger' if a_hi > a_lo else 'not larger'} above 80 deg; "
                         f"the thesis saw larger errors there).")
    raw_a, cal_a = result["raw"]["agreement"], result["calibrated_held_out"]["agreement"]
    lines += ["", "In-sample least squares (the thesis row) has zero mean residual by "
              "construction, so its bias is 0; the thesis' 0.31 suggests its line was not scored "
              "on exactly its own fit data. The leave-one-flexion-out row scores each flexion "
              "with a line fitted on the others.", "",
              f"Calibration (held out) vs raw: |bias| {abs(cal_a['bias']):.2f} vs "
              f"{abs(raw_a['bias']):.2f} deg; widest limit of agreement "
              f"{cal_a['max_abs_loa']:.2f} vs {raw_a['max_abs_loa']:.2f} deg.", ""]
    return "\n".join(lines)


def write_report(result: dict[str, Any], out: Path, extra: dict[str, Any] | None = None,
                 ) -> tuple[Path, Path]:
    """Write ``report.md`` and ``report.json`` (no arrays) into ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    js = {k: v for k, v in result.items() if k != "series"}
    js["thesis_table_5_1"] = THESIS_TABLE_5_1
    js["provenance"] = provenance()
    if extra:
        js.update(extra)
    md_path, js_path = out / "report.md", out / "report.json"
    md = report_markdown(result)
    if extra and "hand_feedback" in extra:
        hf = extra["hand_feedback"]
        md += ("\n## Hand-state feedback (Fig. 5.8)\n\n"
               f"Simulated glove on the SoftHand, {hf['n']} samples, targets "
               f"{hf['targets']!r}: joint-angle error RMSE {hf['rmse_deg']:.2f} deg, max "
               f"{hf['max_abs_deg']:.2f} deg (worst joint {hf['worst_joint']}). "
               f"Picture: {hf['picture']}.\n")
    md_path.write_text(md)
    js_path.write_text(json.dumps(js, indent=2))
    return md_path, js_path
