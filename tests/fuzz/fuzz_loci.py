"""Coverage-guided fuzzing (atheris) of the CSV and G-code readers, the locus builders and the
program planner.

Any input must either give a valid Locus or raise servotraj.InputError; anything else (another
exception, a crash in the C++ core, a locus with non-finite geometry) is a bug. The first byte
selects the mode: below 250, its value mod 5 (the locus readers and builders); 250-251 the whole
program reader (``gcode.read_program``, with and without required feeds); 252-255 the program
planner on what reads, where its samples are few (the planner's own lower bound,
``program_budget``, at most ``_PLAN_SAMPLES``) and with a time budget of 2 s: InputError and
NoSolutionError are its answers, anything else is a bug.

    python tests/fuzz/fuzz_loci.py tests/fuzz/corpus -max_total_time=60
"""
import math
import os
import sys
import tempfile

import atheris
import numpy as np

with atheris.instrument_imports():
    from servotraj import _core, gcode, program, program_budget
    from servotraj.blocks import blocks_of
    from servotraj.errors import InputError, ServotrajError
    from servotraj.loci import load_locus

#: Most samples (the planner's lower bound) a fuzz input is planned with: an execution stays fast.
_PLAN_SAMPLES = 20_000
_SETTINGS = program.SCHEMA.defaults()
_SETTINGS[""]["time_budget"] = 2.0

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


def _program(body: bytes, plan: bool, feeds_required: bool) -> None:
    path = os.path.join(_TMP, "program.ngc")
    with open(path, "wb") as f:
        f.write(body)
    try:
        prog = gcode.read_program(path, feeds_required=feeds_required)
    except InputError:
        return
    assert prog.items, "a program with no items was read"
    for mv in prog.moves:
        assert all(math.isfinite(v) for v in mv.start + mv.end), mv
        assert math.isfinite(mv.xy_length_m), mv
    if not plan:
        return
    machine = program._machine(_SETTINGS)
    blocks = blocks_of(prog)
    caps = [program.move_caps_m_s(b.moves, machine) for b in blocks]
    try:
        program_budget.check_program(prog.path, blocks, machine, caps)
    except InputError:
        return
    need = sum(program_budget.block_samples(b, c, 0.0, machine.sample_time_s)[0] for b, c in zip(blocks, caps))
    if need > _PLAN_SAMPLES:
        return
    try:
        p = program.plan_program(prog, _SETTINGS)
    except ServotrajError:
        return
    assert p.t.size > 0 and np.all(np.isfinite(p.t)), p.t
    assert np.all(np.isfinite(p.relative)), "non-finite samples"


def test_one_input(data: bytes) -> None:
    if not data:
        return
    if data[0] >= 250:
        _program(data[1:], plan=data[0] >= 252, feeds_required=data[0] != 250)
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
