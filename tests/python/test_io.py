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
