"""An exact toppra path for a servotraj Locus: no spline fit.

toppra asks a path for q(s), q'(s) and q''(s) at its gridpoints. A Locus is lines and circular
arcs parameterised by arc length s, so all three are closed forms per segment:
line: q = p0 + u t, q' = t, q'' = 0; arc about c of radius R, angle phi = phi0 + sigma u / R
(sigma = sign of the sweep): q = c + R (cos phi, sin phi), q' = sigma (-sin phi, cos phi),
q'' = -(cos phi, sin phi) / R. At a joint between segments the incoming segment's values are used
(the curvature jumps there; the tangent does not on the loci benchmarked).
"""
from __future__ import annotations

import numpy as np


class LocusPath:
    """Evaluates a Locus and its first two arc-length derivatives, vectorised over s.

    ``path(s, order)`` follows toppra's ``AbstractGeometricPath`` protocol; use :func:`toppra_path`
    to get an instance of a real toppra subclass.
    """

    def __init__(self, locus):
        segs = list(locus.segments)
        if not segs:
            raise ValueError("empty locus")
        self.length = float(locus.length)
        self._ends = np.array([locus.segment_start(i + 1) for i in range(len(segs))], dtype=float)
        self._starts = np.array([locus.segment_start(i) for i in range(len(segs))], dtype=float)
        self._is_arc = np.array([str(s.kind).endswith("Arc") for s in segs])
        self._p0 = np.array([np.asarray(s.start, dtype=float) for s in segs])
        self._dir = np.zeros((len(segs), 2))
        self._center = np.array([np.asarray(s.center, dtype=float) for s in segs])
        self._radius = np.array([s.radius_m for s in segs], dtype=float)
        self._phi0 = np.array([s.start_angle_rad for s in segs], dtype=float)
        self._sigma = np.array([np.sign(s.sweep_rad) if s.sweep_rad != 0 else 1.0 for s in segs])
        for i, s in enumerate(segs):
            if not self._is_arc[i]:
                d = np.asarray(s.end, dtype=float) - np.asarray(s.start, dtype=float)
                self._dir[i] = d / np.linalg.norm(d)

    @property
    def dof(self) -> int:
        """Two axes, x and y."""
        return 2

    @property
    def path_interval(self) -> np.ndarray:
        """[0, length] (m)."""
        return np.array([0.0, self.length])

    def joints(self) -> np.ndarray:
        """Arc lengths of the interior segment joints (m)."""
        return self._ends[:-1].copy()

    def __call__(self, path_positions, order: int = 0) -> np.ndarray:
        scalar = np.ndim(path_positions) == 0
        s = np.clip(np.atleast_1d(np.asarray(path_positions, dtype=float)), 0.0, self.length)
        i = np.minimum(np.searchsorted(self._ends, s, side="left"), len(self._ends) - 1)
        u = s - self._starts[i]
        arc = self._is_arc[i]
        out = np.empty((s.size, 2))
        line = ~arc
        if order == 0:
            out[line] = self._p0[i[line]] + u[line, None] * self._dir[i[line]]
        elif order == 1:
            out[line] = self._dir[i[line]]
        elif order == 2:
            out[line] = 0.0
        else:
            raise ValueError(f"order must be 0, 1 or 2, got {order}")
        if arc.any():
            ia = i[arc]
            r = self._radius[ia]
            sig = self._sigma[ia]
            phi = self._phi0[ia] + sig * u[arc] / r
            c, sn = np.cos(phi), np.sin(phi)
            if order == 0:
                out[arc] = self._center[ia] + r[:, None] * np.stack([c, sn], axis=1)
            elif order == 1:
                out[arc] = sig[:, None] * np.stack([-sn, c], axis=1)
            else:
                out[arc] = -np.stack([c, sn], axis=1) / r[:, None]
        return out[0] if scalar else out


def toppra_path(locus):
    """A toppra ``AbstractGeometricPath`` subclass instance evaluating ``locus`` exactly."""
    from toppra.interpolator import AbstractGeometricPath

    class _ToppraLocusPath(AbstractGeometricPath):
        def __init__(self, inner: LocusPath):
            self.inner = inner

        def __call__(self, path_positions, order: int = 0):
            return self.inner(path_positions, order)

        @property
        def dof(self):
            return 2

        @property
        def path_interval(self):
            return self.inner.path_interval

    return _ToppraLocusPath(LocusPath(locus))
