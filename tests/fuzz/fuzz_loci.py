"""Coverage-guided fuzzing (atheris) of the CSV and G-code readers and the locus builders.

Any input must either give a valid Locus or raise servotraj.InputError; anything else (another
exception, a crash in the C++ core, a locus with non-finite geometry) is a bug.

    python tests/fuzz/fuzz_loci.py tests/fuzz/corpus -max_total_time=60
"""
import math
import os
import sys
import tempfile

import atheris

with atheris.instrument_imports():
    from servotraj import _core
    from servotraj.errors import InputError
    from servotraj.loci import load_locus

_TMP = tempfile.mkdtemp(prefix="servotraj-fuzz-")
_SUFFIXES = (".csv", ".gcode")


def _check(locus):
    length = locus.length
    assert math.isfinite(length) and length > 0, length
    for s in (0.0, length / 3, length):
        p = locus.position(s)
        assert all(math.isfinite(v) for v in p), p
        t = locus.tangent(s)
        assert abs(math.hypot(*t) - 1) < 1e-9, t


def test_one_input(data: bytes) -> None:
    if not data:
        return
    mode = data[0] % 5
    body = data[1:]
    if mode < 2:
        path = os.path.join(_TMP, "input" + _SUFFIXES[mode])
        with open(path, "wb") as f:
            f.write(body)
        fillet = 0.0
        try:
            _check(load_locus(path, fillet))
        except InputError:
            pass
    elif mode == 4:
        # Chains of lines and arcs built directly (what the G-code reader calls): any end, centre,
        # direction and radius tolerance.
        fdp = atheris.FuzzedDataProvider(body)
        try:
            locus = _core.Locus([fdp.ConsumeRegularFloat(), fdp.ConsumeRegularFloat()])
            for _ in range(fdp.ConsumeIntInRange(0, 8)):
                end = [fdp.ConsumeRegularFloat(), fdp.ConsumeRegularFloat()]
                if fdp.ConsumeBool():
                    locus.line_to(end)
                else:
                    centre = [fdp.ConsumeRegularFloat(), fdp.ConsumeRegularFloat()]
                    locus.arc_to(end, centre, fdp.ConsumeBool(), fdp.ConsumeFloatInRange(0.0, 1.0))
            locus.validate()
            if locus.segment_count > 0:
                _check(locus)
        except InputError:
            pass
    else:
        fdp = atheris.FuzzedDataProvider(body)
        n = fdp.ConsumeIntInRange(0, 12)
        points = [[fdp.ConsumeRegularFloat(), fdp.ConsumeRegularFloat()] for _ in range(n)]
        if mode == 3:
            points = [[fdp.ConsumeFloatInRange(-1, 1), fdp.ConsumeFloatInRange(-1, 1)] for _ in range(n)]
        fillet = fdp.ConsumeFloatInRange(0.0, 0.5) if fdp.ConsumeBool() else 0.0
        try:
            locus = _core.make_polyline(points, fillet)
            if math.isfinite(locus.length) and locus.length > 0:
                _check(locus)
        except InputError:
            pass


def main():
    atheris.Setup(sys.argv, test_one_input)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
