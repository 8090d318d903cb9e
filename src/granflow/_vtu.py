"""A VTK XML unstructured-grid writer (``.vtu``, binary, zlib) for :mod:`granflow.export`.

It writes the layout meshio writes and reads (``Points``; ``Cells``: ``connectivity, offsets,
types``; ``PointData``; ``CellData``), with the same bytes but the comment line, one array at a
time: a point-data generator keeps one array in memory at a time, and the blocks of each array
are compressed on two threads (zlib runs without the interpreter lock).  Floats are written as
float32, flags as uint8 and integers as int32 (:func:`vtu_array`).
"""

from __future__ import annotations

import zlib

import numpy as np


def vtu_array(values):
    """``values`` in the type ``field.vtu`` stores: float32 floats (the viewing precision; the
    exact record is ``field.npz``), uint8 flags, int32 integers (the net indices, codes and
    ``field_index`` are far below 2**31)."""
    values = np.asarray(values)
    if values.dtype.kind == "f":
        return values.astype(np.float32)
    if values.dtype.kind == "b" or values.dtype == np.uint8:
        return values.astype(np.uint8)
    return values.astype(np.int32)


def vtu_cells(blocks, points):
    """Cell blocks with the narrowest connectivity type the points allow (int32 below 2**31)."""
    kind = np.int32 if len(points) < 2**31 else np.int64
    return [(name, np.asarray(cells, dtype=kind)) for name, cells in blocks]


#: zlib level of the ParaView files.  Measured on the arrays of a default run's ``field.vtu``
#: (12.0 MB float32): level 1 gives 4.68 MB in 0.15 s, the default 6 4.57 MB in 0.48 s, 9
#: 4.56 MB in 1.38 s: level 1 keeps the write fast for 2.5 % more bytes.
ZLIB_LEVEL = 1
#: The blocks an array is compressed in (VTK's zlib format: a header of the block sizes, then
#: the blocks, each compressed on its own), as meshio and VTK write them.
ZLIB_BLOCK = 32768
#: VTK cell types of the cell blocks.
_VTK_TYPES = {"line": 3, "triangle": 5, "quad": 9}
_VTK_NAMES = {np.dtype(np.float32): "Float32", np.dtype(np.float64): "Float64", np.dtype(np.int32): "Int32",
              np.dtype(np.int64): "Int64", np.dtype(np.uint8): "UInt8"}


def _compressed(values, pool):
    """``values`` as the base64 text of VTK's zlib format: a ``UInt32`` header (number of blocks,
    block size, size of the last block, each block's compressed size) and the blocks of
    :data:`ZLIB_BLOCK` bytes, compressed at :data:`ZLIB_LEVEL` (on the threads of ``pool``:
    zlib runs without the interpreter lock)."""
    import base64

    data = memoryview(np.ascontiguousarray(values)).cast("B")
    blocks = -(-len(data) // ZLIB_BLOCK)
    last = len(data) - (blocks - 1) * ZLIB_BLOCK
    batch = 64  # blocks per task: enough work per task, both cores busy on any array of size
    tasks = [data[k * ZLIB_BLOCK:(k + batch) * ZLIB_BLOCK] for k in range(0, blocks, batch)]

    def compress(chunk):
        return [zlib.compress(chunk[k:k + ZLIB_BLOCK], ZLIB_LEVEL) for k in range(0, len(chunk), ZLIB_BLOCK)]

    parts = [b for done in pool.map(compress, tasks) for b in done]
    header = np.array([blocks, ZLIB_BLOCK, last] + [len(b) for b in parts], dtype=np.uint32)
    return base64.b64encode(header.tobytes()) + base64.b64encode(b"".join(parts))


def _write_array(fh, name, values, pool):
    """One ``DataArray`` element, compressed (:func:`_compressed`)."""
    values = np.asarray(values)
    components = f' NumberOfComponents="{values.shape[1]}"' if values.ndim == 2 else ""
    fh.write(f'<DataArray type="{_VTK_NAMES[values.dtype]}" Name="{name}"{components} format="binary">\n'.encode())
    fh.write(_compressed(values, pool))
    fh.write(b"\n</DataArray>\n")


def write_mesh(path, points, blocks, point_data, cell_data):
    """An unstructured-grid VTU file (VTK XML, binary, zlib), written array by array: ``points``
    (an array or a function returning it), cell ``blocks`` ``[(type, cells)]``, ``point_data``
    (a mapping or an iterable of ``(name, values)``, each converted by :func:`vtu_array` as it
    is written, so that a generator keeps one array in memory at a time) and ``cell_data``.

    The layout is meshio's (which reads it back): ``Points``, then ``Cells`` (``connectivity``,
    ``offsets``, ``types``), ``PointData``, ``CellData``."""
    from concurrent.futures import ThreadPoolExecutor

    from ._version import __version__

    points = vtu_array(points() if callable(points) else points)
    cells = vtu_cells(blocks, points)
    total = sum(len(c) for _, c in cells)
    items = point_data.items() if hasattr(point_data, "items") else point_data
    with open(path, "wb") as fh, ThreadPoolExecutor(max_workers=2) as pool:
        fh.write(b'<?xml version="1.0"?>\n<VTKFile type="UnstructuredGrid" version="0.1" byte_order="LittleEndian" '
                 b'compressor="vtkZLibDataCompressor">\n')
        fh.write(f"<!--This file was created by granflow {__version__}-->\n<UnstructuredGrid>\n"
                 f'<Piece NumberOfPoints="{len(points)}" NumberOfCells="{total}">\n<Points>\n'.encode())
        _write_array(fh, "Points", points, pool)
        fh.write(b"</Points>\n<Cells>\n")
        kind = cells[0][1].dtype if cells else np.int32
        _write_array(fh, "connectivity", np.concatenate([c.ravel() for _, c in cells]).astype(kind), pool)
        ends = np.cumsum([len(c) * c.shape[1] for _, c in cells])
        offsets = [start + c.shape[1] * np.arange(1, len(c) + 1, dtype=kind)
                   for start, (_, c) in zip(np.concatenate([[0], ends[:-1]]), cells)]
        _write_array(fh, "offsets", np.concatenate(offsets).astype(kind), pool)
        _write_array(fh, "types", np.concatenate([np.full(len(c), _VTK_TYPES[t], dtype=np.int64) for t, c in cells]),
                     pool)
        fh.write(b"</Cells>\n<PointData>\n")
        del points
        for name, values in items:
            _write_array(fh, name, vtu_array(values), pool)
        fh.write(b"</PointData>\n<CellData>\n")
        for name, values in cell_data.items():
            _write_array(fh, name, np.concatenate([vtu_array(v) for v in values]), pool)
        fh.write(b"</CellData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n")
