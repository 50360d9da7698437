"""Progress on stderr (rimless._progress): a few lines in a log, a live bar on a terminal. A long
run whose stderr is a file writes a start line, about one line a minute and an end line, at most
MAX_LINES in all however long it runs; a short run writes nothing."""
from __future__ import annotations

import io
import itertools
import re

import pytest

from rimless import _progress, cli, hybrid
from rimless._progress import FIRST_LINE_AFTER, LINE_EVERY, MAX_LINES, LogProgress, progress


class Clock:
    """A clock that advances `step` seconds each time it is read."""

    def __init__(self, step: float):
        self.now, self.step = 0.0, step

    def __call__(self) -> float:
        self.now += self.step
        return self.now


def _log(n: int, step: float, total: int | None) -> list[str]:
    stream = io.StringIO()
    items = list(LogProgress(range(n), total, "sweep: ", "pt", stream, clock=Clock(step)))
    assert items == list(range(n))          # the loop's items, unchanged
    return stream.getvalue().splitlines()


@pytest.mark.parametrize("n, step", [(10_000, 1.08), (100_000, 0.108), (360, 30.0)])
def test_a_long_run_in_a_log_writes_a_start_line_a_few_lines_and_an_end_line(n, step):
    """Runs of 3 hours (and 3 h of 360 slow points): at most MAX_LINES lines, one at start and end."""
    lines = _log(n, step, n)
    assert 3 <= len(lines) <= MAX_LINES, lines
    assert all(line.startswith("rimless: progress: sweep: ") for line in lines)
    assert "started: " in lines[0] and lines[-1].startswith(f"rimless: progress: sweep: done: {n} of {n} pt (100 %)")
    assert sum("started" in line for line in lines) == 1 and sum("done" in line for line in lines) == 1


def test_a_ten_minute_run_writes_about_one_line_a_minute():
    lines = _log(600, 1.0, 600)              # 600 s: a start line at 10 s, then one a minute, the end
    counts = [int(re.search(r"(\d+) of 600", line).group(1)) for line in lines]
    assert len(lines) == 2 + (600 - FIRST_LINE_AFTER) // LINE_EVERY, lines
    assert counts[0] == FIRST_LINE_AFTER and counts[-1] == 600
    assert all(b - a == LINE_EVERY for a, b in itertools.pairwise(counts[:-1]))


def test_an_unknown_total_spaces_its_lines_further_apart():
    lines = _log(20_000, 1.0, None)          # 5.6 hours, length unknown
    assert 3 <= len(lines) <= MAX_LINES and "about ? left" in lines[0], lines


def test_a_short_run_writes_nothing():
    assert _log(100, 0.05, 100) == []        # 5 s < FIRST_LINE_AFTER


def test_a_terminal_gets_a_live_bar_and_disabled_progress_gets_the_items(monkeypatch):
    import tqdm

    class Terminal(io.StringIO):
        def isatty(self) -> bool:
            return True
    bar = progress(range(3), 3, stream=Terminal())
    assert isinstance(bar, tqdm.tqdm) and list(bar) == [0, 1, 2]
    items = range(3)
    assert progress(items, 3, enabled=False, stream=Terminal()) is items
    assert isinstance(progress(items, 3, stream=io.StringIO()), LogProgress)


def test_a_long_multiplier_sweep_with_stderr_to_a_file_writes_at_most_twenty_lines(monkeypatch, capsys):
    """`rimless multiplier` over 60 points that take 4 simulated minutes each (4 hours): its
    stderr, not a terminal, gets a few progress lines and nothing else; stdout gets every row."""
    monkeypatch.setattr(_progress, "_clock", Clock(240.0))
    assert cli.main(["multiplier", "0.5:1.5:60", "0.1", "--model", "linear"]) == 0
    out, err = capsys.readouterr()
    lines = err.splitlines()
    assert 3 <= len(lines) <= 20 and all(line.startswith("rimless: progress: ") for line in lines), err
    rows = out.splitlines()
    assert len(rows) == 61 and rows[0] == "u0,t_set,qbar,multiplier,reason"
    assert float(rows[-1].split(",")[2]) == hybrid.qbar(1.5, 0.1, model="linear")


def test_a_bar_updated_by_hand_writes_the_same_few_lines(monkeypatch):
    """`progress_bar` (verify's stages): in a log, a start line once a stage is done after
    FIRST_LINE_AFTER seconds, and the end line; nothing for a run that ends in an exception."""
    stream = io.StringIO()
    monkeypatch.setattr(_progress, "_clock", Clock(30.0))
    with _progress.progress_bar(7, desc="verify", stream=stream) as bar:
        for _ in range(7):
            bar.update()
    lines = stream.getvalue().splitlines()
    assert lines[0].startswith("rimless: progress: verify: started: 1 of 7 it")
    # 3.5 simulated minutes: a start line, about one a minute, the end line.
    assert lines[-1].startswith("rimless: progress: verify: done: 7 of 7 it (100 %)") and len(lines) <= 2 + 4
    stream = io.StringIO()
    with pytest.raises(KeyboardInterrupt), _progress.progress_bar(7, desc="verify", stream=stream) as bar:
        bar.update()
        raise KeyboardInterrupt
    assert "done" not in stream.getvalue()
