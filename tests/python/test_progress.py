"""Progress feedback: tqdm on terminals, a short plain counter elsewhere, nothing when quiet."""
import io

import servotraj.progress as progress_mod
from servotraj.progress import Progress, progress, track


def test_plain_counter_reports_quarters_and_the_end(monkeypatch):
    monkeypatch.setattr(progress_mod, "_MIN_INTERVAL_S", 0.0)
    out = io.StringIO()
    with progress(8, "search", stream=out, use_tqdm=False) as bar:
        for _ in range(8):
            bar.update()
    lines = out.getvalue().splitlines()
    assert lines[:3] == ["search: 2/8 (25%)", "search: 4/8 (50%)", "search: 6/8 (75%)"]
    assert lines[3].startswith("search: 8/8 done in ") and len(lines) == 4


def test_plain_counter_is_short_for_quick_work():
    out = io.StringIO()
    list(track(range(1000), "quick", stream=out, use_tqdm=False))
    assert len(out.getvalue().splitlines()) == 1  # only the final line within a second


def test_quiet_prints_nothing_and_still_counts():
    out = io.StringIO()
    with Progress(5, "x", quiet=True, stream=out) as bar:
        bar(3, 5)
        bar(5)
    assert out.getvalue() == "" and bar.done == 5


def test_callback_form_sets_absolute_counts_and_totals():
    out = io.StringIO()
    bar = Progress(None, "nodes", stream=out, use_tqdm=False)
    bar(10, 40)
    bar(40)
    bar.close()
    assert bar.total == 40 and bar.done == 40
    assert out.getvalue().splitlines()[-1].startswith("nodes: 40/40 done")


def test_tqdm_bar_when_asked():
    assert progress_mod.have_tqdm()
    out = io.StringIO()
    with Progress(4, "frames", stream=out, use_tqdm=True) as bar:
        for _ in range(4):
            bar.update()
        assert bar._bar is not None and bar._bar.n == 4 and bar._bar.total == 4
    assert out.getvalue().startswith("\rframes:")


def test_no_tqdm_bar_on_a_pipe():
    with Progress(4, "frames", stream=io.StringIO()) as bar:  # StringIO is not a terminal
        assert bar._bar is None


def test_note_shows_extra_figures_beside_the_count(monkeypatch):
    monkeypatch.setattr(progress_mod, "_MIN_INTERVAL_S", 0.0)
    out = io.StringIO()
    bar = Progress(4, "coop search", stream=out, use_tqdm=False, unit="level")
    bar(1, 4, nodes=30)
    bar(4, 4, nodes=619)
    bar.close()
    lines = out.getvalue().splitlines()
    assert lines[0] == "coop search: 1/4 levels (25%), nodes 30"
    assert lines[-1].startswith("coop search: 4/4 levels done in ") and lines[-1].endswith(", nodes 619")
