import json
import math

import numpy as np
import pytest

from servotraj.io import atomic_output, read_csv, write_csv, write_json


def test_atomic_output_moves_files_only_on_success(tmp_path):
    out = tmp_path / "plan"
    with atomic_output(out) as stage:
        write_csv(stage / "t.csv", ["t", "x"], [np.arange(3.0), np.arange(3.0) ** 2])
        assert not out.exists()
    back = read_csv(out / "t.csv")
    assert back["x"].tolist() == [0.0, 1.0, 4.0]
    assert [p.name for p in tmp_path.iterdir()] == ["plan"]


def test_atomic_output_leaves_nothing_on_failure(tmp_path):
    out = tmp_path / "plan"
    with pytest.raises(RuntimeError):
        with atomic_output(out) as stage:
            write_json(stage / "summary.json", {"a": 1})
            raise RuntimeError("verification failed")
    assert list(tmp_path.iterdir()) == []


def test_json_is_strict_and_numpy_friendly(tmp_path):
    write_json(tmp_path / "s.json", {"x": np.float64(1.5), "bad": math.nan, "arr": np.arange(2)})
    data = json.loads((tmp_path / "s.json").read_text())
    assert data == {"x": 1.5, "bad": None, "arr": [0, 1]}


# ---- whole-folder replacement (issue 15, item 4 and D1, D8, D9, D15) ---------------------------

import os  # noqa: E402

from servotraj.errors import InputError  # noqa: E402
from servotraj.io import MANIFEST, force_overwrite, read_input_bytes  # noqa: E402


def _plan(out, names):
    with atomic_output(out) as stage:
        for n in names:
            (stage / n).write_text(n)


def test_atomic_output_replaces_the_whole_folder(tmp_path):
    out = tmp_path / "plan"
    _plan(out, ["a.csv", "old.png"])
    _plan(out, ["a.csv"])
    assert sorted(p.name for p in out.iterdir()) == [MANIFEST, "a.csv"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan"]


def test_atomic_output_keeps_the_old_folder_when_the_new_one_fails(tmp_path):
    out = tmp_path / "plan"
    _plan(out, ["a.csv"])
    with pytest.raises(RuntimeError):
        with atomic_output(out) as stage:
            (stage / "b.csv").write_text("b")
            raise RuntimeError("failed")
    assert sorted(p.name for p in out.iterdir()) == [MANIFEST, "a.csv"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan"]


def test_atomic_output_refuses_a_folder_of_foreign_files_unless_forced(tmp_path):
    out = tmp_path / "plan"
    out.mkdir()
    (out / "mine.txt").write_text("x")
    with pytest.raises(InputError, match="holds files servotraj did not write"):
        _plan(out, ["a.csv"])
    assert (out / "mine.txt").exists()
    with force_overwrite():
        _plan(out, ["a.csv"])
    assert not (out / "mine.txt").exists()


def test_atomic_output_merge_replaces_only_the_staged_names(tmp_path):
    out = tmp_path / "demo"
    out.mkdir()
    (out / "case").mkdir()
    with atomic_output(out, merge=True) as stage:
        (stage / "table.md").write_text("t")
    assert (out / "case").is_dir() and (out / "table.md").read_text() == "t"


def test_atomic_output_sweeps_what_a_killed_run_left(tmp_path):
    dead = tmp_path / ".st-partial-999999999-abc"
    dead.mkdir()
    _plan(tmp_path / "plan", ["a.csv"])
    assert not dead.exists()


def test_read_input_bytes_refuses_fifos_and_large_files(tmp_path):
    os.mkfifo(tmp_path / "f")
    with pytest.raises(InputError, match="not a regular file"):
        read_input_bytes(tmp_path / "f", "CSV file")
    (tmp_path / "big").write_bytes(b"x" * 2000)
    with pytest.raises(InputError, match="more than"):
        read_input_bytes(tmp_path / "big", "CSV file", max_bytes=1000)
    assert read_input_bytes(tmp_path / "big", "CSV file") == b"x" * 2000


def test_a_run_killed_before_its_swap_leaves_the_old_plan_whole(tmp_path):
    import subprocess
    import sys

    out = tmp_path / "plan"
    _plan(out, ["summary.json", "trajectory.csv"])
    code = ("import os, sys\nfrom servotraj.io import atomic_output\n"
            f"with atomic_output({str(out)!r}) as stage:\n"
            "    (stage / 'summary.json').write_text('new')\n"
            "    os._exit(9)\n")  # killed: no clean-up runs at all
    assert subprocess.run([sys.executable, "-c", code]).returncode == 9
    assert (out / "summary.json").read_text() == "summary.json"  # the old plan, whole
    assert len(list(tmp_path.iterdir())) == 2  # and what the killed run staged
    _plan(tmp_path / "other", ["a.csv"])  # the next writer there sweeps it
    assert sorted(p.name for p in tmp_path.iterdir()) == ["other", "plan"]


# ---- the core's CSV writer (issue 12 item 8: a whole program's millions of rows) ----------------

def test_write_csv_is_byte_for_byte_numpy_savetxt(tmp_path, monkeypatch):
    import servotraj.io as sio

    rng = np.random.default_rng(20261216)
    cols = [rng.normal(size=300) * 10.0 ** rng.integers(-12, 12, 300) for _ in range(3)]
    cols[0][:6] = [0.0, -0.0, math.inf, -math.inf, math.nan, 1e22]
    cols.append(np.arange(300.0))
    monkeypatch.setattr(sio, "_CSV_BLOCK_ROWS", 7)  # rows across block boundaries too
    for precision in (6, 12, 17):
        write_csv(tmp_path / "fast.csv", ["a", "b", "c", "line"], cols, precision=precision)
        np.savetxt(tmp_path / "np.csv", np.column_stack(cols), delimiter=",", header="a,b,c,line", comments="",
                   fmt=f"%.{precision}g")
        assert (tmp_path / "fast.csv").read_bytes() == (tmp_path / "np.csv").read_bytes()
    write_csv(tmp_path / "empty.csv", ["t"], [np.zeros(0)])
    assert (tmp_path / "empty.csv").read_bytes() == b"t\n"


def test_csv_written_and_read_in_pieces_is_the_whole_csv(tmp_path, monkeypatch):
    # trajectory.csv of a long program is written and read back a piece at a time: the same bytes
    # as one write, and the same rows as one read, wherever the pieces end.
    from servotraj import io

    rng = np.random.default_rng(3)
    cols = [rng.normal(size=1001) for _ in range(3)]
    io.write_csv(tmp_path / "whole.csv", ["a", "b", "c"], cols, precision=17)
    with io.CsvWriter(tmp_path / "pieces.csv", ["a", "b", "c"], precision=17) as w:
        for i in range(0, 1001, 300):
            w.write([c[i:i + 300] for c in cols])
    assert (tmp_path / "pieces.csv").read_bytes() == (tmp_path / "whole.csv").read_bytes()
    monkeypatch.setattr(io, "_CSV_READ_BYTES", 333)
    pieces = list(io.read_csv_chunks(tmp_path / "pieces.csv"))
    whole = io.read_csv(tmp_path / "whole.csv")
    assert len(pieces) > 10
    for name in "abc":
        assert np.array_equal(np.concatenate([p[name] for p in pieces]), whole[name])
    (tmp_path / "empty.csv").write_text("a,b,c\n")
    with pytest.raises(io.InputError, match="no data rows"):
        list(io.read_csv_chunks(tmp_path / "empty.csv"))


# ---- the core's CSV reader and the fast JSON writer (ninth stop: the command users run) ----------

#: Values where formatting and parsing go wrong first: signed zeros, the ends of the fixed notation,
#: subnormals, the extremes, integers past 2**53, and ties at 12 and 17 significant digits
#: (1234567890125 has 13 digits ending in 5; 2**-1074 and 0.5 are exact binary fractions).
EDGE = [0.0, -0.0, 1e-5, -1e-5, 1e-4, 9.99999999999995e-5, 1e16, 1e17, 9999999999999998.0, 2.0 ** 53 + 2,
        5e-324, -5e-324, 2.2250738585072014e-308, 2.225073858507201e-308, 1.7976931348623157e308,
        -1.7976931348623157e308, 1234567890125.0, 1234567890135.0, 0.5, 2.5, 0.125, 0.1 + 0.2, 1 / 3,
        123456789012.5, 0.0001234567890125, math.inf, -math.inf, 3.0, -7.0]


def _bits(a):
    return np.ascontiguousarray(a, dtype=np.float64).view(np.int64)


@pytest.mark.parametrize("precision", [12, 17])
def test_csv_rows_writes_each_edge_value_as_python_percent_g(precision):
    from servotraj import _core

    data = np.array([EDGE], dtype=float)
    expected = ",".join(f"%.{precision}g" % v for v in EDGE) + "\n"
    assert _core.csv_rows(data, precision).decode() == expected


def test_the_core_csv_reader_gives_np_loadtxt_s_arrays_to_the_bit(tmp_path, monkeypatch):
    # What the writer writes, read back by the core and by np.loadtxt (the general path): the same
    # bits, NaN and signed zeros included, at every precision, in one read or in pieces.
    from servotraj import io

    rng = np.random.default_rng(20261217)
    cols = [rng.normal(size=2000) * 10.0 ** rng.integers(-320, 300, 2000) for _ in range(3)]
    cols[0][:len(EDGE)] = EDGE
    cols[1][:3] = [math.nan, -0.0, 0.0]
    cols.append(np.arange(2000.0))
    for precision in (6, 12, 17):
        write_csv(tmp_path / "p.csv", ["a", "b", "c", "line"], cols, precision=precision)
        lines = (tmp_path / "p.csv").read_text().splitlines()[1:]
        general = np.loadtxt(lines, delimiter=",", ndmin=2)
        fast = read_csv(tmp_path / "p.csv")
        for i, name in enumerate(["a", "b", "c", "line"]):
            assert np.array_equal(_bits(fast[name]), _bits(general[:, i]))
        monkeypatch.setattr(io, "_CSV_READ_BYTES", 1000)
        pieces = list(io.read_csv_chunks(tmp_path / "p.csv"))
        assert len(pieces) > 10
        for i, name in enumerate(["a", "b", "c", "line"]):
            assert np.array_equal(_bits(np.concatenate([p[name] for p in pieces])), _bits(general[:, i]))
        monkeypatch.undo()


def test_the_core_csv_reader_leaves_every_other_text_to_the_general_reader():
    from servotraj import _core

    rows = _core.csv_parse_rows(b"1,-2.5e-3\nnan,-inf\n-0,4", 2)  # the last line without its '\n'
    assert np.array_equal(_bits(rows), _bits([[1.0, -0.0025], [math.nan, -math.inf], [-0.0, 4.0]]))
    for text in [b"1,2\n\n3,4\n", b"1,2\r\n", b"+1,2\n", b" 1,2\n", b"1,2,3\n", b"1\n", b"1,\n", b",1\n",
                 b"1,2,\n", b"1e400,2\n", b"1e-400,2\n", b"Infinity,2\n", b"-nan,2\n", b"nan(1),2\n", b"0x1p3,2\n",
                 b"1_0,2\n", b"1,2 # c\n", b"1.2.3,4\n", b"1e,2\n", b"--1,2\n", "1,\u00b2\n".encode()]:
        assert _core.csv_parse_rows(text, 2) is None, text


@pytest.mark.parametrize("body", [b"1,2\n3\n", b"1,2\n3,x\n", b"", b"\n\n", b"1,2\n\n3,4\r\n", b"1,2\n1,2,3\n",
                                  b"a\n", b"1,2\n3,4\n"])
def test_csv_reading_refuses_and_reads_as_the_general_reader_does(tmp_path, monkeypatch, body):
    # The same refusals, with the same messages, and the same rows, with the core reader as without it.
    from servotraj import io

    path = tmp_path / "t.csv"
    path.write_bytes((b"x,y\n" if body != b"" else b"") + body)

    def outcome():
        results = []
        for read in (lambda: list(io.read_csv_chunks(path)), lambda: [io.read_csv(path)]):
            try:
                results.append([{k: _bits(v).tolist() for k, v in piece.items()} for piece in read()])
            except (ValueError, io.InputError) as e:
                results.append((type(e).__name__, str(e)))
        return results

    fast = outcome()
    # The general reader as it was: no core rows, and the header read from the decoded text.
    monkeypatch.setattr(io, "_fast_rows", lambda text, columns: None)
    monkeypatch.setattr(io, "_peel_header", lambda text: None)
    assert fast == outcome()


def test_write_json_writes_json_dump_s_text(tmp_path):
    from servotraj import io

    rng = np.random.default_rng(7)
    data = {"a": [int(i) for i in range(5)], "b": [[1, 0.1 + 0.2, -0.0, 1e16, 5e-324, 2 ** 70, 10 ** 400]] * 3,
            "c": {"d": [], "e": {}, "f": [True, False, None, "x\u00e9\"\n"], "g": [{"h": 1.5}, [], [[]]]},
            "é": np.array([1.0, np.inf, np.nan]), "n": np.int64(3), "r": rng.normal(size=(4, 3)), "t": (1, "2"),
            "empty": "", "deep": [[[[1.0]]], {"x": [0.5, "s", None]}], 3: "int key", "f32": np.float32(0.1)}
    write_json(tmp_path / "fast.json", data)
    expected = json.dumps(io.jsonable(data), indent=2, allow_nan=False) + "\n"
    assert (tmp_path / "fast.json").read_text(encoding="utf-8") == expected
    assert io._indented_json([1.0, [2, "a"]]) == json.dumps([1.0, [2, "a"]], indent=2)
    for odd in ([math.nan], [1, math.inf], {1: 2}, {"a": {2.5: 1}}, [object()]):  # left to the json module
        with pytest.raises(io._NotPlain):
            io._indented_json(odd)


def test_a_byte_that_is_not_utf_8_is_named_by_its_offset_in_the_file(tmp_path, monkeypatch):
    # Regression (review): the header peeled off before decoding shifted the position the message
    # quoted; it names the byte's offset in the file, in every block the file is read in.
    from servotraj import io

    rows = [f"{i},{2 * i}\n".encode() for i in range(60)]
    rows[50] = b"5\xe90,100\n"
    text = b"x,y\n" + b"".join(rows)
    path = tmp_path / "t.csv"
    path.write_bytes(text)
    where = text.index(b"\xe9")
    for block in (1 << 22, 64):
        monkeypatch.setattr(io, "_CSV_READ_BYTES", block)
        with pytest.raises(InputError, match=rf"byte {where} of the file \(b'\\xe9'\) is not UTF-8"):
            list(io.read_csv_chunks(path))
