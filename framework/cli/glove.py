"""``mantra glove calibrate|evaluate``: the SoftHand data-glove (thesis section 5.4).

- ``calibrate``: the two-pose calibration (hand fully open, then fully closed) of the
  five-finger glove, from the simulated glove, two CSV recordings, or a live glove on UDP
  or a serial port (interactive); writes a calibration file for the ``softhand_glove``
  sensor (``calibration: FILE``).
- ``evaluate``: the accuracy evaluation of section 5.4.1 on the simulated bench or a
  recorded bench CSV: Table 5.1 (bias, SD, 95 % limits of agreement, ICC), error by angle
  range, the Fig. 5.7 plots and the Fig. 5.8 hand-state feedback picture.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import typer

from mantra.cli import params as opt
from mantra.errors import ValidationError

CSV = opt.in_file("CSV recording", ".csv")


def _read_pose(src: Any, n: int) -> np.ndarray:
    src.flush()  # readings queued while the hand moved belong to no pose
    return np.stack([src.read().voltages for _ in range(n)])


def _csv_pose(path: str) -> np.ndarray:
    from mantra.glove.stream import CSVSource

    src = CSVSource(path)
    return np.stack([s.voltages for s in src])


def _save_bench_csv(path: Path, rec: Any) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    data = np.column_stack([rec.t, rec.seq, rec.angle, rec.voltage, rec.flexion])
    np.savetxt(path, data, delimiter=",", header="t,seq,angle,voltage,flexion", comments="",
               fmt=["%.2f", "%d", "%.2f", "%.6f", "%d"])


def register(app: typer.Typer) -> None:
    glove = typer.Typer(rich_markup_mode=None, help="SoftHand data-glove: calibration and accuracy evaluation.",
                        no_args_is_help=True)
    app.add_typer(glove, name="glove")

    @glove.command("calibrate")
    def calibrate(
        out: str = typer.Option("glove_calibration.npz", "-o", "--out",
                                parser=opt.out_file(".npz"), help="calibration file to write"),
        sim: bool = typer.Option(False, "--sim", help="use the simulated glove"),
        seed: int = typer.Option(0, parser=opt.seed(), help="seed of the simulated glove"),
        open_csv: str | None = typer.Option(None, parser=CSV,
                                            help="CSV recorded with the hand open"),
        closed_csv: str | None = typer.Option(None, parser=CSV,
                                              help="CSV recorded with the hand closed"),
        udp: str | None = typer.Option(None, help="live glove on UDP HOST:PORT"),
        serial: str | None = typer.Option(None, help="live glove on a serial port"),
        samples: int = typer.Option(
            100, parser=opt.count(2, 100_000, "the glove sends 100 readings a second"),
            help="readings per pose (live glove)"),
        timeout: float = typer.Option(2.0, parser=opt.real(0.01, 3600.0, unit="s"),
                                      help="seconds of silence that count as a disconnected "
                                           "live glove"),
    ) -> None:
        """Two-pose calibration: per-finger voltages of the fully open and closed hand."""
        from mantra.glove.calibration import TwoPoseCalibration
        from mantra.glove.mapping import FINGERS

        chosen = [n for n, v in (("--sim", sim), ("--open-csv/--closed-csv",
                                                   open_csv or closed_csv),
                                 ("--udp", udp), ("--serial", serial)) if v]
        if len(chosen) != 1:
            raise ValidationError(f"give exactly one glove source (--sim, --open-csv and "
                                  f"--closed-csv, --udp HOST:PORT or --serial PORT); got "
                                  f"{', '.join(chosen) or 'none'}")
        if sim:
            from mantra import registry

            src = registry.get("sensor", "softhand_glove")().simulated_source(
                seed, r_flat_spread=0.3)
            V_open, V_closed = src.open_readings, src.closed_readings
        elif open_csv or closed_csv:
            if not (open_csv and closed_csv):
                raise ValidationError("give both --open-csv and --closed-csv")
            V_open, V_closed = _csv_pose(open_csv), _csv_pose(closed_csv)
        else:
            from mantra.glove.stream import SerialSource, UDPSource

            if udp:
                host, _, port = udp.rpartition(":")
                if not port.isdigit() or not 0 < int(port) <= 65535:
                    raise ValidationError(f"--udp must be HOST:PORT with a port from 1 to "
                                          f"65535; got {udp!r}")
                live: Any = UDPSource(host or "127.0.0.1", int(port), timeout=timeout)
            else:
                live = SerialSource(str(serial), timeout=timeout)
            with live:
                typer.prompt("Open the hand fully and press Enter", default="",
                             show_default=False)
                V_open = _read_pose(live, samples)
                typer.prompt("Close the hand fully and press Enter", default="",
                             show_default=False)
                V_closed = _read_pose(live, samples)
        cal = TwoPoseCalibration().fit(V_open, V_closed, channels=FINGERS)
        path = cal.save(out)
        for f, a, b, s in zip(FINGERS, cal.v_open_, cal.v_closed_, cal.noise_, strict=True):
            typer.echo(f"{f:<7} open {a:.4f} V  closed {b:.4f} V  noise SD {1e3 * s:.2f} mV")
        typer.echo(f"wrote {path}")

    @glove.command("evaluate")
    def evaluate(
        out: str = typer.Option("glove_eval", "-o", "--out", parser=opt.out_folder(),
                                help="output folder"),
        csv: str | None = typer.Option(None, parser=CSV,
                                       help="recorded bench CSV (t,seq,angle,voltage"
                                            "[,flexion]); default: simulated bench"),
        seed: int = typer.Option(0, parser=opt.seed(), help="seed of the simulated bench"),
        raw_range: str = typer.Option("two_pose", parser=opt.choice("two_pose", "spec"),
                                      help="V_min/V_max of eq. 5.24 on the simulated bench: "
                                           "two_pose or spec"),
        v_min: float | None = typer.Option(None, parser=opt.real(unit="V"),
                                           help="V_min of eq. 5.24 (CSV)"),
        v_max: float | None = typer.Option(None, parser=opt.real(unit="V"),
                                           help="V_max of eq. 5.24 (CSV)"),
        calibration: str | None = typer.Option(
            None, parser=opt.in_file("calibration (.npz from 'mantra glove calibrate')",
                                     ".npz"),
            help="V_min/V_max of eq. 5.24 from a 'glove calibrate' file: the open and closed "
                 "voltages of --finger"),
        finger: str = typer.Option("index", help="with --calibration: the finger whose "
                                                 "sensor the bench flexes"),
        save_recording: str | None = typer.Option(None, parser=opt.out_file(".csv"),
                                                  help="also write the simulated bench run "
                                                       "as CSV"),
        hand: bool = typer.Option(True, "--hand/--no-hand",
                                  help="write the hand-state feedback picture (pybullet)"),
        targets: str = typer.Option("limits", parser=opt.choice("limits", "synergy"),
                                    help="glove joint targets for the hand picture: limits "
                                         "(thesis) or synergy"),
    ) -> None:
        """Table 5.1 agreement, ICC, error by angle range, Fig. 5.7 and 5.8 into --out."""
        from mantra.glove.evaluation import (
            add_other_raw_range,
            bench_data_from_csv,
            bench_data_from_recording,
            evaluate_bench,
            write_report,
        )
        from mantra.glove.mapping import GloveRangeWarning
        from mantra.glove.plots import write_figures

        if calibration is not None:
            if v_min is not None or v_max is not None:
                raise ValidationError("give --calibration or --v-min/--v-max, not both")
            from mantra.glove.calibration import TwoPoseCalibration

            cal = TwoPoseCalibration.load(calibration)
            if finger not in cal.channels_:
                raise ValidationError(f"--finger {finger!r} is not a channel of {calibration} "
                                      f"(it has {', '.join(cal.channels_)})")
            i = list(cal.channels_).index(finger)
            v_min, v_max = float(cal.v_open_[i]), float(cal.v_closed_[i])
        outdir = Path(out)
        if csv is not None:
            data = bench_data_from_csv(csv, v_min, v_max)
        else:
            from mantra.glove.bench import run_bench

            rec = run_bench(seed)
            if save_recording:
                _save_bench_csv(Path(save_recording), rec)
            data = bench_data_from_recording(rec, raw_range)
            if v_min is not None or v_max is not None:
                from dataclasses import replace

                data = replace(data, v_min=data.v_min if v_min is None else v_min,
                               v_max=data.v_max if v_max is None else v_max,
                               source=data.source + (f", V range from {calibration}"
                                                     if calibration else ", V range given"))
        outdir.mkdir(parents=True, exist_ok=True)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", GloveRangeWarning)
            result = evaluate_bench(data)
        if csv is None and v_min is None and v_max is None:
            # the simulated bench: the raw mapping with the other voltage range too
            add_other_raw_range(result, rec, raw_range)
        for w in caught:
            typer.echo(f"warning: {w.message}", err=True)
        extra: dict[str, Any] = {}
        if hand:
            from mantra.glove.overlay import hand_feedback

            extra["hand_feedback"] = hand_feedback(outdir / "hand_feedback.png", seed, targets)
        md, js = write_report(result, outdir, extra)
        figs = write_figures(outdir, result)
        raw_a = result["raw"]["agreement"]
        cal_a = result["calibrated_held_out"]["agreement"]
        icc = result["raw"]["icc"].get("icc")
        typer.echo(json.dumps({
            "n": result["data"]["n"],
            "raw": {"bias": round(raw_a["bias"], 3), "loa": [round(raw_a["loa_low"], 3),
                                                             round(raw_a["loa_high"], 3)]},
            "calibrated_held_out": {"bias": round(cal_a["bias"], 3),
                                    "loa": [round(cal_a["loa_low"], 3),
                                            round(cal_a["loa_high"], 3)]},
            "icc_raw": None if icc is None else round(icc, 4)}))
        typer.echo(f"wrote {md}, {js}, " + ", ".join(str(f) for f in figs)
                   + (f", {outdir / 'hand_feedback.png'}" if hand else ""))
