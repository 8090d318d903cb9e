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


#: Bytes of one compression task (64 blocks): enough work per task to keep both cores busy.
_BATCH = 64 * ZLIB_BLOCK


def _batches(parts):
    """The bytes of the arrays ``parts`` one after the other, in pieces of :data:`_BATCH` (views of
    a single array; copies where a piece spans two)."""
    views = [memoryview(np.ascontiguousarray(p)).cast("B") for p in parts]
    if len(views) == 1:
        for k in range(0, len(views[0]), _BATCH):
            yield views[0][k:k + _BATCH]
        return
    piece = bytearray()
    for view in views:
        pos = 0
        while pos < len(view):
            take = min(_BATCH - len(piece), len(view) - pos)
            piece += view[pos:pos + take]
            pos += take
            if len(piece) == _BATCH:
                yield bytes(piece)
                piece = bytearray()
    if piece:
        yield bytes(piece)


def _compress(piece):
    return [zlib.compress(piece[k:k + ZLIB_BLOCK], ZLIB_LEVEL) for k in range(0, len(piece), ZLIB_BLOCK)]


def _write_compressed(fh, parts, pool):
    """The arrays ``parts``, one after the other, in VTK's zlib format as base64 text into ``fh``:
    a ``UInt32`` header (number of blocks, block size, size of the last block, each block's
    compressed size) and the blocks of :data:`ZLIB_BLOCK` bytes, compressed at
    :data:`ZLIB_LEVEL` on the threads of ``pool`` (zlib runs without the interpreter lock), a
    few pieces in flight at a time.  The blocks are encoded as they are written (in runs of a
    multiple of three bytes, so that the text is that of the whole): only the compressed bytes of
    the array are held, never a copy of them or their text."""
    import base64
    from collections import deque

    size = sum(np.asarray(p).nbytes for p in parts)
    blocks = -(-size // ZLIB_BLOCK)
    last = size - (blocks - 1) * ZLIB_BLOCK
    done, pending = deque(), deque()
    for piece in _batches(parts):
        pending.append(pool.submit(_compress, piece))
        if len(pending) > 4:
            done.extend(pending.popleft().result())
    while pending:
        done.extend(pending.popleft().result())
    header = np.array([blocks, ZLIB_BLOCK, last] + [len(b) for b in done], dtype=np.uint32)
    fh.write(base64.b64encode(header.tobytes()))
    carry = b""
    while done:
        run, size = [carry], len(carry)
        while done and size < _BATCH:
            run.append(done.popleft())
            size += len(run[-1])
        run = b"".join(run)
        cut = len(run) - len(run) % 3 if done else len(run)
        fh.write(base64.b64encode(run[:cut]))
        carry = run[cut:]
    if carry:
        fh.write(base64.b64encode(carry))


def _write_array(fh, name, values, pool):
    """One ``DataArray`` element, compressed (:func:`_write_compressed`); ``values`` an array or a list
    of arrays of one type written one after the other (the connectivity of several blocks)."""
    parts = [np.asarray(p) for p in values] if isinstance(values, list) else [np.asarray(values)]
    components = f' NumberOfComponents="{parts[0].shape[1]}"' if parts[0].ndim == 2 else ""
    fh.write(f'<DataArray type="{_VTK_NAMES[parts[0].dtype]}" Name="{name}"{components} format="binary">\n'.encode())
    _write_compressed(fh, parts, pool)
    fh.write(b"\n</DataArray>\n")


def write_mesh(path, points, blocks, point_data, cell_data, release=False):
    """An unstructured-grid VTU file (VTK XML, binary, zlib), written array by array: ``points``
    (an array or a function returning it), cell ``blocks`` ``[(type, cells)]``, ``point_data``
    (a mapping or an iterable of ``(name, values)``, each converted by :func:`vtu_array` as it
    is written, so that a generator keeps one array in memory at a time) and ``cell_data``.

    The layout is meshio's (which reads it back): ``Points``, then ``Cells`` (``connectivity``,
    ``offsets``, ``types``), ``PointData``, ``CellData``.  With ``release`` the list ``blocks`` is
    emptied once the cells are written, so that their arrays are freed before the point data."""
    from concurrent.futures import ThreadPoolExecutor

    from ._version import __version__

    points = vtu_array(points() if callable(points) else points)
    kind = np.int32 if len(points) < 2**31 else np.int64
    # each block's cells an array or a list of arrays (its pieces, e.g. one per region)
    pieces = [(name, [np.asarray(c, dtype=kind) for c in (cells if isinstance(cells, list) else [cells])])
              for name, cells in blocks]
    total = sum(len(c) for _, block in pieces for c in block)
    if release:
        blocks.clear()
    items = point_data.items() if hasattr(point_data, "items") else point_data
    with open(path, "wb") as fh, ThreadPoolExecutor(max_workers=2) as pool:
        fh.write(b'<?xml version="1.0"?>\n<VTKFile type="UnstructuredGrid" version="0.1" byte_order="LittleEndian" '
                 b'compressor="vtkZLibDataCompressor">\n')
        fh.write(f"<!--This file was created by granflow {__version__}-->\n<UnstructuredGrid>\n"
                 f'<Piece NumberOfPoints="{len(points)}" NumberOfCells="{total}">\n<Points>\n'.encode())
        _write_array(fh, "Points", points, pool)
        del points
        fh.write(b"</Points>\n<Cells>\n")
        flat = [c for _, block in pieces for c in block if len(c)]
        _write_array(fh, "connectivity", [c.ravel() for c in flat], pool)
        ends = np.cumsum([c.size for c in flat])
        offsets = [start + c.shape[1] * np.arange(1, len(c) + 1, dtype=kind)
                   for start, c in zip(np.concatenate([[0], ends[:-1]]).astype(kind), flat)]
        _write_array(fh, "offsets", offsets, pool)
        del offsets
        _write_array(fh, "types", [np.full(len(c), _VTK_TYPES[name], dtype=np.uint8) for name, block in pieces
                                   for c in block if len(c)], pool)
        del pieces, flat
        fh.write(b"</Cells>\n<PointData>\n")
        for name, values in items:
            _write_array(fh, name, vtu_array(values), pool)
        fh.write(b"</PointData>\n<CellData>\n")
        for name, values in cell_data.items():  # per block, an array or a list of pieces
            _write_array(fh, name, [vtu_array(p) for v in values for p in (v if isinstance(v, list) else [v])
                                    if len(p)], pool)
        fh.write(b"</CellData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n")
