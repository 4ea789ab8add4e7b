"""`servotraj verify` reads a mintime plan's trajectory.csv in pieces and checks it window by window
(a long plan read whole took about 1 GB): the figures are the whole columns' ones."""

import pytest

from servotraj import cli
from servotraj.verify import program as verify_program


def _figures(report):
    return [(c.name, c.value, c.bound, c.ok) for c in report.checks]


@pytest.mark.parametrize("flags", [(), ("--robots", "1"), ("--jerk", "50"), ("--locus", "rectangle", "--vmax", "0.3",
                                                                             "--jerk", "20", "--robots", "1"),
                                   ("--locus", "v", "--chord-tolerance", "1e-4")])
def test_a_mintime_plan_in_pieces_and_windows_verifies_as_its_whole_columns(tmp_path, monkeypatch, flags):
    # Regression (review): verify read a mintime plan whole. It now takes it in windows, as the
    # program verify does; differences, chords and shares across the windows' edges carried over,
    # the figures are those of one window, on the plan and on a copy tampered with on a window's
    # first sample.
    from servotraj.io import read_csv, read_json
    from servotraj.verify import standalone_summary, verify_chunks, verify_plan

    out = tmp_path / "out"
    assert cli.main(["mintime", "--out", str(out), "--no-plots", "--quiet", "--force", *flags]) == 0
    summary = standalone_summary(out, read_json(out / "summary.json"))
    clean = read_csv(out / "trajectory.csv")
    n = clean["t"].size
    bad = {k: v.copy() for k, v in clean.items()}
    k = n // 2 // 16 * 16  # the first sample of a 16-sample window
    bad["xa"][k] += 1e-4
    bad["xc"][k] += 1e-4
    whole = [_figures(verify_plan(cols, summary)) for cols in (clean, bad)]
    assert all(ok for *_, ok in whole[0]) and not all(ok for *_, ok in whole[1])
    monkeypatch.setattr(verify_program, "CHUNK_SAMPLES", 16)
    for rows in (1, 7, 1000):
        for cols, want in zip((clean, bad), whole):
            def pieces(cols=cols, rows=rows):
                return ({key: v[i:i + rows] for key, v in cols.items()} for i in range(0, n, rows))

            assert _figures(verify_chunks(pieces, summary)) == want, rows


def test_verify_dir_reads_a_mintime_plan_in_pieces_and_catches_a_fault_across_their_edge(tmp_path, monkeypatch):
    from servotraj import io
    from servotraj.errors import InputError
    from servotraj.verify import STREAMED, standalone_summary, verify_dir, verify_plan

    assert "mintime" in STREAMED
    out = tmp_path / "out"
    assert cli.main(["mintime", "--out", str(out), "--no-plots", "--quiet", "--force"]) == 0
    summary = standalone_summary(out, io.read_json(out / "summary.json"))
    whole = _figures(verify_plan(io.read_csv(out / "trajectory.csv"), summary))
    assert any("share" in name for name, *_ in whole)  # the second pass is exercised
    read = []
    chunks = io.read_csv_chunks
    monkeypatch.setattr("servotraj.verify.read_plan", None)  # never read whole

    def counted(*args, **kwargs):
        for piece in chunks(*args, **kwargs):
            read.append(len(piece["t"]))
            yield piece

    monkeypatch.setattr("servotraj.verify.read_csv_chunks", counted)
    monkeypatch.setattr(io, "_CSV_READ_BYTES", 700)
    monkeypatch.setattr(verify_program, "CHUNK_SAMPLES", 16)
    assert _figures(verify_dir(out)) == whole
    assert len(read) > 10 and max(read) < 20
    text = (out / "trajectory.csv").read_bytes()
    edge = 7 * 700
    start = text.rfind(b"\n", 0, edge) + 1  # the row that the edge cuts
    end = text.index(b"\n", edge)
    row = text[start:end].split(b",")
    row[1] = repr(float(row[1]) + 1e-4).encode()  # robot A's x off by 0.1 mm: a jump in acceleration
    (out / "trajectory.csv").write_bytes(text[:start] + b",".join(row) + text[end:])
    failed = [c.name for c in verify_dir(out).checks if not c.ok]
    assert "max |x''| of robot A (m/s^2)" in failed
    (out / "trajectory.csv").write_bytes(text[:start] + b",".join(row[:-1]) + text[end:])  # a ragged row
    with pytest.raises(InputError, match="trajectory.csv: not a servotraj trajectory"):
        verify_dir(out)


@pytest.mark.parametrize("kind", ["mintime", "program"])
@pytest.mark.parametrize("column", [0, 1, 3, 6])
def test_a_sample_that_is_not_a_number_fails_in_any_window(tmp_path, monkeypatch, kind, column):
    # Regression (review): the windows' running maxima took max(x, nan) = x, so a NaN past the first
    # window of a mintime or a program plan was "verified". Each value is now counted apart.
    from servotraj.verify import verify_dir

    out = tmp_path / "out"
    if kind == "mintime":
        assert cli.main(["mintime", "--out", str(out), "--no-plots", "--quiet", "--force"]) == 0
    else:
        src = tmp_path / "p.ngc"
        src.write_text("G21 G90 F600\nG1 X10 Y0\nG1 X10 Y10\nG2 X0 Y10 I-5 J0\nG1 X0 Y0\nM2\n")
        assert cli.main(["program", str(src), "--out", str(out), "--no-plots", "--quiet", "--force"]) == 0
    monkeypatch.setattr(verify_program, "CHUNK_SAMPLES", 16)
    assert verify_dir(out).ok
    lines = (out / "trajectory.csv").read_bytes().split(b"\n")
    row = lines[1 + 5 * 16 + 3].split(b",")  # a sample of the sixth window
    row[column] = b"nan"
    lines[1 + 5 * 16 + 3] = b",".join(row)
    (out / "trajectory.csv").write_bytes(b"\n".join(lines))
    report = verify_dir(out)
    failed = [c.name for c in report.checks if not c.ok]
    assert "sample values that are not finite numbers" in failed
    assert not report.ok
