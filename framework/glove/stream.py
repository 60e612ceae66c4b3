"""Glove stream sources: serial port, UDP, CSV replay and the simulated bench/glove.

The glove's micro-controller sends 100 samples a second. Wire format (serial lines and
UDP datagrams alike): one ASCII line per sample, comma- or whitespace-separated::

    seq, t, v_little, v_ring, v_middle, v_index, v_thumb

``seq`` is the sample's sequence number, ``t`` its timestamp (s) on the micro-controller,
the voltages are pinky to thumb (a one-channel bench sends one voltage). A CSV replay
has a header naming ``t``, ``seq`` and the channel columns (truth columns optional).

Every source's :meth:`~StreamSource.read` returns one :class:`GloveSample` or raises
:class:`~mantra.errors.SensorError` when the stream is disconnected, silent for longer than
its timeout, or sends an unparsable line. :class:`StreamMonitor` watches sequence numbers
and timestamps and warns :class:`DroppedSampleWarning` on gaps.
"""

from __future__ import annotations

import csv
import socket
import time
import warnings
from abc import ABC, abstractmethod
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from mantra.errors import SensorError, SensorWarning, ValidationError
from mantra.glove.mapping import FINGERS


class DroppedSampleWarning(SensorWarning):
    """The glove stream skipped samples (a sequence-number or timestamp gap).

    Occasional drops are normal on a radio link; many mean interference or a host that
    reads too slowly. The sensor keeps the last good joint angles only for the samples
    that arrived.
    """


@dataclass
class GloveSample:
    """One glove sample.

    Attributes
    ----------
    seq : int
    t : float
        Source timestamp (s).
    voltages : array of shape (c,)
    truth : array or None
        Ground truth when the source knows it (bench angle (1,), or joint angles (19,)).
    """

    seq: int
    t: float
    voltages: np.ndarray
    truth: np.ndarray | None = None


def parse_line(line: str | bytes, n_channels: int = len(FINGERS), where: str = "stream",
               ) -> GloveSample:
    """Parse ``seq, t, v_1 .. v_c`` (see the module docstring).

    Raises
    ------
    SensorError
        Wrong number of fields or a field that is not a number.
    """
    text = line.decode("ascii", errors="replace") if isinstance(line, bytes) else line
    parts = [p for p in text.replace(",", " ").split()]
    if len(parts) != 2 + n_channels:
        raise SensorError(
            f"{where}: a glove line needs {2 + n_channels} fields (seq, t and {n_channels} "
            f"voltages); got {len(parts)} in {text.strip()[:80]!r}")
    try:
        seq = int(float(parts[0]))
        vals = np.array([float(p) for p in parts[1:]])
    except ValueError:
        raise SensorError(f"{where}: non-numeric field in glove line {text.strip()[:80]!r}"
                          ) from None
    if not np.all(np.isfinite(vals)):
        raise SensorError(f"{where}: NaN or infinite value in glove line {text.strip()[:80]!r}")
    return GloveSample(seq=seq, t=float(vals[0]), voltages=vals[1:])


def format_line(sample: GloveSample) -> str:
    """The wire line of a sample (inverse of :func:`parse_line`)."""
    vs = ",".join(f"{v:.6f}" for v in np.asarray(sample.voltages).ravel())
    return f"{sample.seq},{sample.t:.4f},{vs}\n"


class StreamSource(ABC):
    """A source of glove samples; a context manager and an iterator."""

    channels: tuple[str, ...] = FINGERS
    #: replays only: deliver each sample at its timestamp (100 Hz for a glove recording)
    realtime: bool = False
    _t0: float | None = None

    def _pace(self, t: float) -> None:
        """Sleep until sample time ``t`` (s) relative to the first sample, when realtime."""
        if not self.realtime:
            return
        now = time.monotonic()
        if self._t0 is None:
            self._t0 = now - t
        wait = self._t0 + t - now
        if wait > 0:
            time.sleep(wait)

    @abstractmethod
    def read(self) -> GloveSample:
        """The next sample; :class:`SensorError` if disconnected or silent too long;
        ``StopIteration`` at the end of a finite replay."""

    def close(self) -> None:  # noqa: B027 - sources without a handle have nothing to close
        """Release the port/socket/file."""

    def flush(self) -> int:
        """Discard samples already queued (live sources), e.g. before a calibration pose,
        so stale readings of the previous pose are not taken; returns how many."""
        return 0

    def __enter__(self) -> StreamSource:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def __iter__(self) -> Iterator[GloveSample]:
        while True:
            try:
                yield self.read()
            except StopIteration:
                return


class SerialSource(StreamSource):
    """Glove on a serial port (pyserial, imported lazily).

    Parameters
    ----------
    port : str
        e.g. ``/dev/ttyUSB0`` or ``COM3``, or a pyserial URL (``loop://``,
        ``socket://host:port``, ``rfc2217://...``).
    baudrate : int, default 115200
    timeout : float, default 0.5
        Seconds without a line after which the glove counts as disconnected.
    """

    def __init__(self, port: str, baudrate: int = 115200, timeout: float = 0.5,
                 channels: tuple[str, ...] = FINGERS) -> None:
        try:
            import serial
        except ModuleNotFoundError:
            raise SensorError("reading a glove on a serial port needs pyserial: "
                              "pip install 'mantra[glove]'") from None
        self.port, self.timeout, self.channels = port, float(timeout), tuple(channels)
        self._serial_mod = serial
        try:
            self._ser = serial.serial_for_url(port, baudrate=baudrate, timeout=timeout)
        except (serial.SerialException, OSError, ValueError) as exc:
            raise SensorError(f"cannot open serial port {port!r}: {exc}. Check the glove's "
                              f"receiver is plugged in and the port name") from None

    def read(self) -> GloveSample:
        try:
            line = self._ser.readline()
        except (self._serial_mod.SerialException, OSError) as exc:
            raise SensorError(f"glove on {self.port!r} disconnected: {exc}") from None
        if not line:
            raise SensorError(f"glove on {self.port!r}: no data for {self.timeout:g} s "
                              f"(disconnected or powered off?)")
        return parse_line(line, len(self.channels), f"serial {self.port}")

    def flush(self) -> int:
        n = int(getattr(self._ser, "in_waiting", 0) or 0)
        self._ser.reset_input_buffer()
        return n

    def write(self, data: bytes) -> None:
        """Send bytes to the port (e.g. a start command; the tests loop lines back)."""
        self._ser.write(data)

    def close(self) -> None:
        self._ser.close()


class UDPSource(StreamSource):
    """Glove datagrams on a UDP port (one sample per datagram).

    Parameters
    ----------
    host : str, default "127.0.0.1"
        Address to bind (loopback by default; a glove receiver on the LAN needs its
        interface address).
    port : int, default 0
        0 picks a free port (see :attr:`address`).
    timeout : float, default 0.5
        Seconds of silence after which the glove counts as disconnected.
    """

    def __init__(self, host: str = "127.0.0.1", port: int = 0, timeout: float = 0.5,
                 channels: tuple[str, ...] = FINGERS) -> None:
        self.timeout, self.channels = float(timeout), tuple(channels)
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            self._sock.bind((host, int(port)))
        except OSError as exc:
            self._sock.close()
            raise SensorError(f"cannot listen for the glove on udp {host}:{port}: {exc}"
                              ) from None
        self._sock.settimeout(self.timeout)

    @property
    def address(self) -> tuple[str, int]:
        """The bound ``(host, port)``."""
        host, port = self._sock.getsockname()[:2]
        return str(host), int(port)

    def read(self) -> GloveSample:
        try:
            data, _ = self._sock.recvfrom(4096)
        except TimeoutError:
            h, p = self.address
            raise SensorError(f"glove on udp {h}:{p}: no data for {self.timeout:g} s "
                              f"(disconnected or powered off?)") from None
        except OSError as exc:
            raise SensorError(f"glove udp stream failed: {exc}") from None
        return parse_line(data, len(self.channels), "udp")

    def flush(self) -> int:
        n = 0
        self._sock.setblocking(False)
        try:
            while True:
                self._sock.recvfrom(4096)
                n += 1
        except (BlockingIOError, OSError):
            pass
        finally:
            self._sock.settimeout(self.timeout)
        return n

    def close(self) -> None:
        self._sock.close()


class CSVSource(StreamSource):
    """Replay a recorded CSV (header required).

    Parameters
    ----------
    path : str or Path
    channels : tuple of str, default the five fingers
        Voltage columns, in order (a bench recording: ``("voltage",)``).
    truth_columns : tuple of str, default ()
        Optional ground-truth columns (e.g. ``("angle",)``), returned in ``truth``.
    realtime : bool, default False
        Deliver samples at their recorded timestamps (as the glove would, 100 Hz).

    Raises
    ------
    ValidationError
        A missing file, or required columns missing (named), or a non-numeric cell.
    """

    def __init__(self, path: str | Path, channels: tuple[str, ...] = FINGERS,
                 truth_columns: tuple[str, ...] = (), realtime: bool = False) -> None:
        self.path, self.channels = Path(path), tuple(channels)
        self.realtime = bool(realtime)
        if not self.path.is_file():
            raise ValidationError(f"glove recording {str(self.path)!r} does not exist")
        try:
            with open(self.path, newline="", encoding="utf-8") as fh:
                reader = csv.reader(fh)
                try:
                    header = [h.strip() for h in next(reader)]
                except StopIteration:
                    raise ValidationError(f"glove recording {str(self.path)!r} is empty"
                                          ) from None
                rows = list(reader)
        except (UnicodeDecodeError, csv.Error) as exc:
            raise ValidationError(f"glove recording {str(self.path)!r} is not a CSV text file "
                                  f"({exc}); give the CSV a glove or bench run wrote") from None
        need = ["t", "seq", *self.channels, *truth_columns]
        missing = [c for c in need if c not in header]
        if missing:
            raise ValidationError(
                f"glove recording {str(self.path)!r} lacks column(s) {', '.join(missing)}; it "
                f"has {', '.join(header) or 'no columns'}. Needed: {', '.join(need)}")
        col = {h: i for i, h in enumerate(header)}
        try:
            data = np.array([[float(r[col[c]]) for c in need] for r in rows if r],
                            dtype=float).reshape(-1, len(need))
        except (ValueError, IndexError) as exc:
            raise ValidationError(f"glove recording {str(self.path)!r}: unreadable row "
                                  f"({exc}); every cell of {need} must be a number") from None
        bad = ~np.all(np.isfinite(data), axis=1)
        if bad.any():
            raise ValidationError(f"glove recording {str(self.path)!r}: NaN or infinite values "
                                  f"in {int(bad.sum())} row(s), first data row "
                                  f"{int(np.flatnonzero(bad)[0]) + 1}")
        dt = np.diff(data[:, 0])
        if len(data) > 1 and not (dt > 0).all():
            i = int(np.flatnonzero(dt <= 0)[0])
            what = ("constant" if np.ptp(data[:, 0]) == 0 else
                    "decreasing" if (dt < 0).all() else "not increasing")
            raise ValidationError(
                f"glove recording {str(self.path)!r}: its timestamps (column t) are {what}: "
                f"data row {i + 2} has t = {data[i + 1, 0]:g} after {data[i, 0]:g}; a "
                "recording's rows must be in the order they were read (strictly increasing "
                "t)")
        self.columns = tuple(need)
        self.data = data
        self._n_truth = len(truth_columns)
        self._i = 0

    def __len__(self) -> int:
        return len(self.data)

    def column(self, name: str) -> np.ndarray:
        """One column of the whole recording ``(n,)``."""
        return self.data[:, self.columns.index(name)]

    def read(self) -> GloveSample:
        if self._i >= len(self.data):
            raise StopIteration
        r = self.data[self._i]
        self._i += 1
        c = len(self.channels)
        truth = r[2 + c:] if self._n_truth else None
        self._pace(float(r[0]))
        return GloveSample(seq=int(r[1]), t=float(r[0]), voltages=r[2:2 + c].copy(), truth=truth)


class ArraySource(StreamSource):
    """Replay arrays in memory (the simulated bench and glove use it).

    Parameters
    ----------
    t, seq : array of shape (n,)
    voltages : array of shape (n, c)
    truth : array of shape (n, k), optional
    end : {"stop", "disconnect"}, default "stop"
        At the end: ``StopIteration`` (a finite replay) or :class:`SensorError` (a live
        stream that went away).
    realtime : bool, default False
        Deliver samples at their timestamps.
    """

    def __init__(self, t: Any, seq: Any, voltages: Any, truth: Any = None,
                 channels: tuple[str, ...] = FINGERS, end: str = "stop",
                 realtime: bool = False) -> None:
        self.realtime = bool(realtime)
        self.t = np.asarray(t, dtype=float)
        self.seq = np.asarray(seq, dtype=int)
        self.voltages = np.asarray(voltages, dtype=float).reshape(len(self.t), -1)
        self.truth = None if truth is None else np.asarray(truth, dtype=float).reshape(
            len(self.t), -1)
        self.channels = tuple(channels)
        if self.voltages.shape[1] != len(self.channels):
            raise ValidationError(f"{self.voltages.shape[1]} voltage columns for "
                                  f"{len(self.channels)} channels")
        self.end = end
        self._i = 0

    def __len__(self) -> int:
        return len(self.t)

    def read(self) -> GloveSample:
        i = self._i
        if i >= len(self.t):
            if self.end == "disconnect":
                raise SensorError(f"glove stream ended after {len(self.t)} samples "
                                  f"(disconnected)")
            raise StopIteration
        self._i += 1
        self._pace(float(self.t[i]))
        return GloveSample(seq=int(self.seq[i]), t=float(self.t[i]),
                           voltages=self.voltages[i].copy(),
                           truth=None if self.truth is None else self.truth[i].copy())


def bench_source(seed: int | None = 0, **bench_kwargs: Any) -> ArraySource:
    """The simulated bench of section 5.4.1 as a one-channel stream (truth: the angle)."""
    from mantra.glove.bench import run_bench

    rec = run_bench(seed, **bench_kwargs)
    return ArraySource(rec.t, rec.seq, rec.voltage[:, None], rec.angle[:, None],
                       channels=("voltage",))


@dataclass
class StreamMonitor:
    """Detect dropped samples from sequence numbers and timestamps.

    Parameters
    ----------
    rate_hz : float, default 100.0
        The glove's sample rate.
    gap_factor : float, default 1.5
        A timestamp step above ``gap_factor / rate_hz`` counts as a gap (``round(dt *
        rate) - 1`` samples lost) even when sequence numbers look contiguous.

    Attributes
    ----------
    n_samples, n_dropped : int
        Samples seen and samples inferred lost.
    """

    rate_hz: float = 100.0
    gap_factor: float = 1.5
    n_samples: int = 0
    n_dropped: int = 0
    _last: GloveSample | None = field(default=None, repr=False)

    def check(self, sample: GloveSample) -> int:
        """Account for ``sample``; warn and return how many samples were lost before it.

        Raises
        ------
        SensorError
            Sequence number or timestamp going backwards (a restarted or mixed stream).
        """
        lost = 0
        last = self._last
        if last is not None:
            dseq = sample.seq - last.seq
            dt = sample.t - last.t
            if dseq <= 0 or dt <= 0:
                raise SensorError(
                    f"glove stream went backwards: sample seq {sample.seq} at t={sample.t:.4f} s "
                    f"after seq {last.seq} at t={last.t:.4f} s (restarted micro-controller or "
                    f"two gloves on one port?); reset the stream")
            lost = dseq - 1
            period = 1.0 / self.rate_hz
            if dt > self.gap_factor * period:
                lost = max(lost, int(round(dt / period)) - 1)
            if lost:
                warnings.warn(
                    f"glove stream dropped {lost} sample(s) between seq {last.seq} "
                    f"(t={last.t:.4f} s) and seq {sample.seq} (t={sample.t:.4f} s)",
                    DroppedSampleWarning, stacklevel=2)
        self.n_samples += 1
        self.n_dropped += lost
        self._last = sample
        return lost

    def reset(self) -> None:
        self._last = None
        self.n_samples = self.n_dropped = 0
