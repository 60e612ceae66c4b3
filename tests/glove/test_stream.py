"""Glove streams: line format, CSV replay, UDP and serial loopback, dropped samples."""

import socket

import numpy as np
import pytest

from mantra.errors import SensorError, ValidationError
from mantra.glove.stream import (
    ArraySource,
    CSVSource,
    DroppedSampleWarning,
    GloveSample,
    SerialSource,
    StreamMonitor,
    UDPSource,
    bench_source,
    format_line,
    parse_line,
)


def sample(i, t=None):
    return GloveSample(seq=i, t=i / 100 if t is None else t, voltages=np.full(5, 1.0 + i / 1e3))


def test_line_round_trip():
    s = parse_line(format_line(sample(7)))
    assert s.seq == 7 and s.t == pytest.approx(0.07)
    assert np.allclose(s.voltages, 1.007)
    s2 = parse_line(b"3 0.03 1 2 3 4 5\n")  # whitespace-separated bytes work too
    assert s2.seq == 3 and list(s2.voltages) == [1, 2, 3, 4, 5]


@pytest.mark.parametrize("line", ["1,0.01,1,2,3,4", "1,0.01,1,2,x,4,5", "1,0.01,1,2,nan,4,5"])
def test_bad_lines(line):
    with pytest.raises(SensorError):
        parse_line(line)


def write_csv(path, header, rows):
    path.write_text(",".join(header) + "\n" + "\n".join(",".join(map(str, r)) for r in rows)
                    + "\n")
    return path


def test_csv_replay(tmp_path):
    rows = [[i / 100, i, 1.0, 1.1, 1.2, 1.3, 1.4 + i / 1e3] for i in range(5)]
    p = write_csv(tmp_path / "g.csv", ["t", "seq", "little", "ring", "middle", "index", "thumb"],
                  rows)
    src = CSVSource(p)
    got = list(src)
    assert [s.seq for s in got] == list(range(5))
    assert got[4].voltages[4] == pytest.approx(1.404)


def test_csv_missing_columns_are_named(tmp_path):
    p = write_csv(tmp_path / "g.csv", ["t", "seq", "little", "ring", "index"], [[0, 0, 1, 1, 1]])
    with pytest.raises(ValidationError, match="middle, thumb"):
        CSVSource(p)
    with pytest.raises(ValidationError, match="angle"):
        CSVSource(p, channels=("little",), truth_columns=("angle",))


def test_csv_unreadable_cell(tmp_path):
    p = write_csv(tmp_path / "g.csv", ["t", "seq", "voltage"], [[0, 0, 1.0], [0.01, 1, "oops"]])
    with pytest.raises(ValidationError, match="unreadable"):
        CSVSource(p, channels=("voltage",))


def test_udp_loopback_then_disconnect():
    with UDPSource("127.0.0.1", 0, timeout=0.2) as src:
        tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            for i in range(5):
                tx.sendto(format_line(sample(i)).encode(), src.address)
        finally:
            tx.close()
        got = [src.read() for _ in range(5)]
        assert [s.seq for s in got] == list(range(5))
        with pytest.raises(SensorError, match="no data"):
            src.read()  # the sender went away: a clear error, not a silent wait


def test_serial_loopback_then_disconnect():
    pytest.importorskip("serial")
    src = SerialSource("loop://", timeout=0.1)
    try:
        src.write(format_line(sample(0)).encode() + format_line(sample(1)).encode())
        assert [src.read().seq for _ in range(2)] == [0, 1]
        with pytest.raises(SensorError, match="disconnected"):
            src.read()
    finally:
        src.close()


def test_serial_port_that_does_not_exist():
    pytest.importorskip("serial")
    with pytest.raises(SensorError, match="cannot open serial port"):
        SerialSource("/dev/mantra-no-such-glove")


def test_dropped_samples_from_sequence_gaps():
    mon = StreamMonitor(100.0)
    for i in (0, 1, 2):
        assert mon.check(sample(i)) == 0
    with pytest.warns(DroppedSampleWarning, match="dropped 3"):
        assert mon.check(sample(6)) == 3
    assert mon.n_dropped == 3 and mon.n_samples == 4


def test_dropped_samples_from_timestamp_gaps():
    mon = StreamMonitor(100.0)
    mon.check(sample(0, 0.0))
    with pytest.warns(DroppedSampleWarning):
        assert mon.check(sample(1, 0.05)) == 4  # 50 ms at 100 Hz: 4 missing


def test_stream_going_backwards_is_an_error():
    mon = StreamMonitor(100.0)
    mon.check(sample(5))
    with pytest.raises(SensorError, match="backwards"):
        mon.check(sample(2))


def test_array_source_disconnect():
    src = ArraySource([0.0, 0.01], [0, 1], np.ones((2, 5)), end="disconnect")
    src.read()
    src.read()
    with pytest.raises(SensorError, match="disconnected"):
        src.read()


def test_bench_source_streams_the_whole_run_at_100_hz():
    src = bench_source(seed=3)
    assert len(src) == 6864 and src.channels == ("voltage",)
    assert np.allclose(np.diff(src.t), 0.01)
    mon = StreamMonitor(100.0)
    n = 0
    for s in src:
        mon.check(s)
        n += 1
    assert n == 6864 and mon.n_dropped == 0


def test_realtime_replay_paces_samples_by_their_timestamps(monkeypatch):
    import mantra.glove.stream as stream_mod

    clock = {"now": 100.0}
    waits = []

    def sleep(dt):
        waits.append(dt)
        clock["now"] += dt

    monkeypatch.setattr(stream_mod.time, "monotonic", lambda: clock["now"])
    monkeypatch.setattr(stream_mod.time, "sleep", sleep)
    src = ArraySource(np.arange(6) / 100, np.arange(6), np.ones((6, 5)), realtime=True)
    for _ in range(6):
        src.read()
    assert np.allclose(waits, 0.01)  # the first sample at once, then one per 10 ms
    assert clock["now"] == pytest.approx(100.05)


def test_udp_flush_discards_stale_samples():
    with UDPSource("127.0.0.1", 0, timeout=0.2) as src:
        tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            for i in range(3):
                tx.sendto(format_line(sample(i)).encode(), src.address)
            import time

            time.sleep(0.05)  # let loopback deliver (not a timing assertion)
            assert src.flush() == 3
            tx.sendto(format_line(sample(9)).encode(), src.address)
        finally:
            tx.close()
        assert src.read().seq == 9
