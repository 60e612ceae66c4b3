"""The headline numbers of results/fig5_9/README.md recompute from its stores: every
success rate of the results table (manifest, 4 conditions) and of the off-manifest table,
and the link-frame rates it compares with."""

import re
import sqlite3
from pathlib import Path

import pytest

RESULTS = Path(__file__).resolve().parents[2] / "results"
README = RESULTS / "fig5_9" / "README.md"
CONDITIONS = ("noise_opt", "noise_no_opt", "clean_opt", "clean_no_opt")


def rates(store: Path) -> dict[tuple[str, str], float]:
    db = sqlite3.connect(f"file:{store}?mode=ro&immutable=1", uri=True)  # no -wal/-shm
    rows = db.execute("SELECT method, condition, AVG(success) FROM trials "
                      "WHERE status = 'ok' GROUP BY method, condition").fetchall()
    db.close()
    return {(m, c): 100 * r for m, c, r in rows}


def table(section: str) -> dict[str, list[float]]:
    """First numbers of each cell of the Markdown table under ``section``, by method."""
    text = README.read_text().split(section, 1)[1]
    out = {}
    for line in text.splitlines():
        if line.startswith("| ") and not line.startswith(("| method", "|---")):
            cells = [c.strip() for c in line.strip("|").split("|")]
            name = cells[0].split()[0]
            out[name] = [float(re.search(r"\d+\.\d", c).group()) for c in cells[1:]
                         if re.search(r"\d+\.\d", c) and " / " not in c]
        elif out and not line.startswith("|"):
            break
    return out


@pytest.mark.skipif(not README.is_file(), reason="no results/fig5_9")
def test_results_table_recomputes_from_the_store():
    got = rates(RESULTS / "fig5_9" / "fig5_9.sqlite")
    for method, cells in table("## Results (success rate").items():
        for cond, value in zip(CONDITIONS, cells, strict=True):  # "rate% [CI]" cells
            assert got[(method, cond)] == pytest.approx(value, abs=0.051), (method, cond)


@pytest.mark.skipif(not README.is_file(), reason="no results/fig5_9")
def test_off_manifest_table_recomputes_from_its_store_and_the_link_frame_one():
    new = rates(RESULTS / "fig5_9" / "offmanifest" / "offmanifest.sqlite")
    old = rates(RESULTS / "fig5_9_link_frame" / "offmanifest" / "offmanifest.sqlite")
    main = rates(RESULTS / "fig5_9" / "fig5_9.sqlite")
    rows = table("| method | off the manifest")
    assert set(rows) == {"gmm", "kde", "gmm_kq15", "gmm_kq30"}
    for method, cells in rows.items():
        # "rate% [CI]", link frame, (won / lost: skipped), on the manifest ("-": none)
        assert new[(method, "noise_opt")] == pytest.approx(cells[0], abs=0.051), method
        assert old[(method, "noise_opt")] == pytest.approx(cells[1], abs=0.051), method
        if len(cells) > 2:
            assert main[(method, "noise_opt")] == pytest.approx(cells[2], abs=0.051)
