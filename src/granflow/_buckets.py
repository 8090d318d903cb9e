"""A regular grid of buckets over boxes, to find the boxes that may hold a point (numpy alone).

:class:`granflow.export.CellInterpolator` locates points in the triangles of a results folder's
cells with it: a triangle's bounding box is listed in every bucket it overlaps, so every
triangle that contains a point is among the boxes of the point's bucket.  No spatial index has
to be imported (scipy.spatial costs 0.3-0.6 s to import, more than a default run's figures
spend locating their points).
"""

from __future__ import annotations

import math

import numpy as np

#: Boxes per bucket on average: long thin boxes (a graded net) then overlap a few buckets, not
#: hundreds, and a point has a few dozen boxes to test.
PER_BUCKET = 32.0


def _runs(counts):
    """``(owner, offset)``: for runs of ``counts[i]`` items each, the run and the place in it."""
    owner = np.repeat(np.arange(len(counts)), counts)
    return owner, np.arange(owner.size) - np.repeat(np.cumsum(counts) - counts, counts)


class Buckets:
    """The boxes ``lo``, ``hi`` (each ``(n, 2)``) listed by bucket of square buckets (CSR form,
    ascending box numbers in each bucket)."""

    def __init__(self, lo, hi, per_bucket=PER_BUCKET):
        self.origin = lo.min(axis=0)
        span = np.maximum(hi.max(axis=0) - self.origin, 1e-300)
        side = math.sqrt(span[0] * span[1] / max(len(lo) / per_bucket, 1.0))
        self.shape = np.maximum(np.ceil(span / max(side, 1e-300)).astype(np.int64), 1)
        self.size = span / self.shape
        first, last = self._cell(lo), self._cell(hi)
        nx = last[:, 0] - first[:, 0] + 1
        owner, offset = _runs(nx * (last[:, 1] - first[:, 1] + 1))
        key = (first[owner, 1] + offset // nx[owner]) * self.shape[0] + first[owner, 0] + offset % nx[owner]
        order = np.argsort(key, kind="stable")  # (stable: ascending box numbers in a bucket)
        self.members = owner[order]
        self.starts = np.searchsorted(key[order], np.arange(int(np.prod(self.shape)) + 1))

    def _cell(self, points):
        """Bucket column and row of ``points`` (n, 2), clipped to the grid."""
        return np.clip(np.floor((points - self.origin) / self.size).astype(np.int64), 0, self.shape - 1)

    def pairs(self, points):
        """``(point, box)``: each finite point of ``points`` (n, 2) with every box of its bucket,
        by point and then by ascending box number."""
        index = np.flatnonzero(np.all(np.isfinite(points), axis=1))
        cell = self._cell(points[index])
        key = cell[:, 1] * self.shape[0] + cell[:, 0]
        start = self.starts[key]
        owner, offset = _runs(self.starts[key + 1] - start)
        return index[owner], self.members[start[owner] + offset]
