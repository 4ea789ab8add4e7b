"""GIF animations of coop and mintime plans."""
import json

import numpy as np
import pytest
from PIL import Image, ImageChops

from servotraj.animate import animate_dir, arm_elbows, frame_indices
from servotraj.errors import InputError


def test_frame_indices_span_the_plan_evenly():
    t = np.linspace(0.0, 2.0, 1001)
    idx = frame_indices(t, fps=20, max_frames=120)
    assert idx[0] == 0 and idx[-1] == 1000
    assert len(idx) == 41  # 2 s at 20 fps, plus the last sample
    assert len(frame_indices(t, fps=20, max_frames=10)) == 10
    assert len(frame_indices(np.linspace(0, 0.1, 500), fps=20, max_frames=120)) == 40  # short: slowed down
    assert len(frame_indices(np.linspace(0, 1, 5), fps=20, max_frames=120)) == 5  # never more than samples
    with pytest.raises(InputError):
        frame_indices(np.array([]), 20, 120)


def test_arm_elbows_close_the_two_links():
    rng = np.random.default_rng(1)
    base, links = (0.5, 0.1), (0.25, 0.215)
    for mirrored in (False, True):
        a, b = rng.uniform(0.2, 1.0, 50), rng.uniform(0.3, 1.5, 50)
        sx = -1.0 if mirrored else 1.0
        ex = base[0] + sx * (links[0] * np.sin(a) + links[1] * np.sin(a + b))
        ey = base[1] + links[0] * np.cos(a) + links[1] * np.cos(a + b)
        elbow = arm_elbows(base, links, mirrored, a, ex, ey)
        # (3.12): the elbow is at l2 (sin a, cos a) from the base, x mirrored for robot B.
        np.testing.assert_allclose(elbow[:, 0], base[0] + sx * links[0] * np.sin(a), atol=1e-12)
        np.testing.assert_allclose(elbow[:, 1], base[1] + links[0] * np.cos(a), atol=1e-12)
        np.testing.assert_allclose(np.hypot(ex - elbow[:, 0], ey - elbow[:, 1]), links[1], atol=1e-12)


def _frames(path):
    with Image.open(path) as im:
        frames = []
        for i in range(im.n_frames):
            im.seek(i)
            frames.append(im.convert("RGB"))
        return frames


def _real_coop(out):
    from servotraj import coop
    from servotraj.planner import write_verified

    write_verified(out, coop.plan(coop.SCHEMA.defaults()))
    return out


def _real_mintime(out):
    from servotraj import mintime
    from servotraj.planner import write_verified

    write_verified(out, mintime.plan(mintime.SCHEMA.load(overrides={"": {"locus": "v", "amax": 0.5}})), plots=False)
    return out


@pytest.fixture(scope="module")
def v2(tmp_path_factory):
    """A real two-robot V plan (mintime), shared by the CLI tests."""
    return _real_mintime(tmp_path_factory.mktemp("mintime") / "v2")


def test_arm_elbows_of_a_real_coop_plan(tmp_path):
    """The drawn links close on the written end effectors, with the elbow where FK (3.12) puts it."""
    from servotraj.io import read_csv, read_json

    plan = _real_coop(tmp_path / "coop")
    cols, summary = read_csv(plan / "trajectory.csv"), read_json(plan / "summary.json")
    for name in ("a", "b"):
        r = summary["robots"][name]
        elbow = arm_elbows(r["base"], r["links"], r["mirrored"], cols[f"alpha_{name}"], cols[f"x{name}"],
                           cols[f"y{name}"])
        sx = -1.0 if r["mirrored"] else 1.0
        np.testing.assert_allclose(elbow[:, 0], r["base"][0] + sx * r["links"][0] * np.sin(cols[f"alpha_{name}"]),
                                   atol=1e-9)
        np.testing.assert_allclose(elbow[:, 1], r["base"][1] + r["links"][0] * np.cos(cols[f"alpha_{name}"]), atol=1e-9)


@pytest.mark.parametrize("kind", ["coop", "mintime"])
def test_animation_is_a_gif_whose_frames_move(tmp_path, kind):
    plan = _real_coop(tmp_path / "plan") if kind == "coop" else _real_mintime(tmp_path / "plan")
    gif = animate_dir(plan, max_frames=6, fps=10)
    assert gif == plan / "animation.gif"
    frames = _frames(gif)
    assert len(frames) == 6
    assert frames[0].size == (720, 336)
    # Every frame differs from the one before: the machines move and the path grows.
    for a, b in zip(frames, frames[1:]):
        assert ImageChops.difference(a, b).getbbox() is not None


def test_animate_cli(tmp_path, cli, v2):
    plan = v2
    r = cli("animate", plan, "--out", tmp_path / "x.gif", "--max-frames", "5", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["frames"] == 5 and out["fps"] == 20 and out["gif"].endswith("x.gif")
    r = cli("animate", plan, "--out", tmp_path / "y.gif", "--max-frames", "3", "--quiet")
    assert r.returncode == 0 and r.stdout == "" and r.stderr == ""


@pytest.mark.parametrize("args, needle", [
    (["--fps", "0"], "--fps"),
    (["--fps", "abc"], "--fps"),
    (["--max-frames", "1"], "--max-frames"),
    (["--out", "x.png"], ".gif"),
])
def test_animate_bad_flags(tmp_path, cli, args, needle, v2):
    plan = v2
    r = cli("animate", plan, *args, cwd=tmp_path)
    assert r.returncode == 2
    assert len(r.stderr.strip().splitlines()) == 1 and needle in r.stderr and "Traceback" not in r.stderr


def test_animate_refuses_other_folders(tmp_path, cli):
    from servotraj import belt as belt_planner
    from servotraj.planner import write_verified

    belt = tmp_path / "belt"
    write_verified(belt, belt_planner.plan(), plots=False)
    r = cli("animate", belt)
    assert r.returncode == 2 and "cannot be animated" in r.stderr
    r = cli("animate", tmp_path / "nothing")
    assert r.returncode == 2 and "not found" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def _program_plan(tmp_path):
    from conftest import run_cli

    src = tmp_path / "p.ngc"
    src.write_text("G21 G90 G94\nG0 X1 Y1\nG1 X6 Y1 F600\nG2 X4 Y3 I-2 J0\nG1 X1 Y3\nG4 P0.05\nG0 X0 Y0\nM2\n")
    r = run_cli("program", src, "--no-plots", "--quiet", "--out", tmp_path / "plan")
    assert r.returncode == 0, r.stderr
    return tmp_path / "plan"


def test_a_program_plan_animates_the_same_read_in_small_pieces_as_whole(tmp_path, monkeypatch):
    """`servotraj program`'s plans animate; trajectory.csv read 500 bytes at a time gives the GIF that
    the whole columns (io.read_plan) give."""
    from servotraj import animate, io

    plan = _program_plan(tmp_path)
    summary, columns = io.read_plan(plan)
    whole = animate.animate_mintime(columns, summary, tmp_path / "whole.gif", max_frames=5)
    monkeypatch.setattr(io, "_CSV_READ_BYTES", 500)
    pieces = animate_dir(plan, tmp_path / "pieces.gif", max_frames=5)
    assert pieces.read_bytes() == whole.read_bytes()
    assert len(_frames(pieces)) == 5


@pytest.mark.parametrize("max_rows", [2, 3, 50, 64, 10 ** 6])
def test_decimated_columns_keep_every_kth_row_and_the_last_whatever_the_pieces(tmp_path, monkeypatch, max_rows):
    """The rows kept are those at multiples of the least power of two k that keeps at most max_rows,
    and the last: the same for pieces of 300 bytes and for one piece."""
    from servotraj import animate, io

    n = 1001
    io.write_csv(tmp_path / "t.csv", ["t", "x"], [np.arange(n) * 0.002, np.arange(n) ** 2.0])
    whole = animate.decimated_columns(tmp_path / "t.csv", max_rows)
    monkeypatch.setattr(io, "_CSV_READ_BYTES", 300)
    pieces = animate.decimated_columns(tmp_path / "t.csv", max_rows)
    k = 1
    while -(-n // k) > max_rows:
        k *= 2
    rows = sorted(set(range(0, n, k)) | {n - 1})
    for cols in (whole, pieces):
        assert np.array_equal(cols["x"], np.asarray(rows, float) ** 2)
    assert whole["t"].size <= max_rows + 1
