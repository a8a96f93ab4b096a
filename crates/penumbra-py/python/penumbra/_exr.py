"""A minimal OpenEXR writer: one part, scanlines, no compression, 32-bit float R, G, B.

The layout (OpenEXR file format, version 2): magic and version, a header of attributes
(name, type, size, value) ending with a null byte, a table of scanline offsets, then per
scanline its y, its byte count and the pixels of each channel in alphabetical order (B, G, R).
"""

from __future__ import annotations

import os
import struct
import threading

import numpy as np


def _attr(name: str, kind: str, value: bytes) -> bytes:
    return name.encode() + b"\0" + kind.encode() + b"\0" + struct.pack("<i", len(value)) + value


def encode_exr(image: np.ndarray) -> bytes:
    """The bytes of an EXR file holding ``image`` (float (height, width, 3))."""
    a = np.asarray(image)
    if a.ndim != 3 or a.shape[2] != 3 or a.shape[0] == 0 or a.shape[1] == 0:
        raise ValueError(f"image must have shape (height, width, 3), got {a.shape}")
    if a.dtype.kind != "f":
        raise TypeError(f"image must be a float array, got {a.dtype}")
    h, w = a.shape[0], a.shape[1]
    px = np.ascontiguousarray(a, dtype="<f4")
    chlist = b"".join(c + b"\0" + struct.pack("<iB3xii", 2, 0, 1, 1) for c in (b"B", b"G", b"R")) + b"\0"
    box = struct.pack("<iiii", 0, 0, w - 1, h - 1)
    header = b"".join(
        [
            struct.pack("<ii", 20000630, 2),
            _attr("channels", "chlist", chlist),
            _attr("compression", "compression", b"\0"),
            _attr("dataWindow", "box2i", box),
            _attr("displayWindow", "box2i", box),
            _attr("lineOrder", "lineOrder", b"\0"),
            _attr("pixelAspectRatio", "float", struct.pack("<f", 1.0)),
            _attr("screenWindowCenter", "v2f", struct.pack("<ff", 0.0, 0.0)),
            _attr("screenWindowWidth", "float", struct.pack("<f", 1.0)),
            b"\0",
        ]
    )
    line_bytes = w * 3 * 4
    first = len(header) + 8 * h
    offsets = np.arange(h, dtype="<u8") * (8 + line_bytes) + first
    # Per scanline: y, byte count, then the B, G and R planes of the row.
    planes = px[:, :, ::-1].transpose(0, 2, 1).reshape(h, 3 * w)
    rows = np.empty((h, 2 + 3 * w), dtype="<u4")
    rows[:, 0] = np.arange(h, dtype="<u4")
    rows[:, 1] = line_bytes
    rows[:, 2:] = planes.view("<u4")
    return header + offsets.tobytes() + rows.tobytes()


def write_exr(image: np.ndarray, path: str) -> None:
    """Writes ``image`` to ``path`` atomically (temporary file beside it, fsync, rename)."""
    data = encode_exr(image)
    d, base = os.path.split(os.path.abspath(path))
    tmp = os.path.join(d, f".{base}.{os.getpid()}.{threading.get_ident()}.tmp")
    # Created with the usual permissions (0666 less the umask), as a plain open would.
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o666)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
