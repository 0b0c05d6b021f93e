"""Crafted serialized FMU states for the fuzzer: a genuine state with bad contents and a VALID checksum.

Two formats:
* native (fmu_src/drillstring/fmi/native/ds_cosim.c, "DSNATFMU", its layout in the comment above
  ``ser_size``, version 2): header (t0 at byte 48), the values of every variable by value reference, the core
  state, the String parameter's text (u64 length, bytes), and an FNV-1a 64 checksum of everything before it;
* pythonfmu (fmu_src/drillstring/fmi/plumbing_state.py, "DSFMUST4"): u32 header length, a JSON header (t0,
  parameters "p", the build's "constants", "phase", ..., and "n": the core length), the core state as n float64,
  a CRC-32 of everything before it.
The core state is the C core's ``[u (n_free), v (n_free), scalars, contact scalars of a well]``
(fmu_src/drillstring/core/dscore.h, ds_well.h); the scalar indices (DS_I_MODE, DS_I_WIN, ...) and counts are read
from those headers, not repeated here.

:func:`craft` applies one of :data:`CASES` to a blob and returns the new blob (checksum recomputed), or raises
ValueError when the blob is not in a layout this module knows (the fuzzer counts that: the format changed).
"""

from __future__ import annotations

import json
import re
import struct
import zlib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CORE_H = ROOT / "fmu_src" / "drillstring" / "core" / "dscore.h"
WELL_H = ROOT / "fmu_src" / "drillstring" / "core" / "ds_well.h"
HUGE = 1.7e308

NATIVE_MAGIC, PYTHON_MAGIC = b"DSNATFMU", b"DSFMUST4"
NATIVE_T0, NATIVE_VAL = 48, 72   # byte offsets of t0 and val[0] in the native layout (version 2)


def core_layout() -> tuple[int, dict]:
    """(DS_N_SCALARS, {"DS_I_MODE": 4, ...}) from the C core's header."""
    text = CORE_H.read_text()
    n = int(re.search(r"#define DS_N_SCALARS (\d+)", text).group(1))
    body = re.search(r"enum \{ (DS_I_N = 0,[^}]*)\}", text).group(1)
    names = [w.split("=")[0].strip() for w in body.split(",") if w.strip()]
    return n, {name: i for i, name in enumerate(names)}


N_SCALARS, SCALAR = core_layout()
N_CONTACT = int(re.search(r"#define DS_N_CONTACT (\d+)", WELL_H.read_text()).group(1))   # after the scalars: a well

# case name -> its edits: ("angle", i, value) (u[i] of the core state), ("scalar", DS_I_..., value),
# ("t0", value), ("constant", variable name, value) (a constant or output value carried by the state).
# "control" changes nothing: the re-checksummed genuine state, which must be accepted (it proves that the checksum
# and the layout are right, so that a refusal of the others is meaningful).
CASES = {
    "control (valid contents, checksum recomputed)": [],
    "top angle +1.7e308": [("angle", 0, HUGE)],
    "bit angle -1.7e308": [("angle", -1, -HUGE)],
    "theta0 +1.7e308": [("scalar", "DS_I_THETA0", HUGE)],
    "input work 1.7e308": [("scalar", "DS_I_WIN", HUGE)],
    "damping dissipated 1.7e308": [("scalar", "DS_I_DDAMP", HUGE)],
    "friction dissipated 1.7e308": [("scalar", "DS_I_DFRIC", HUGE)],
    "load work 1.7e308": [("scalar", "DS_I_WLOAD", HUGE)],
    "bit_mode 7": [("scalar", "DS_I_MODE", 7.0)],
    "t0 1e300": [("t0", 1e300)],
    "pipe_elements 5": [("constant", "pipe_elements", 5.0)],
    "bit_mode output 7": [("constant", "bit_mode", 7.0)],
}


def applicable(case: str, desc) -> bool:
    """A case about a constant applies to FMUs that have it."""
    names = {v["name"] for v in desc["variables"]}
    return all(e[0] != "constant" or e[1] in names for e in CASES[case])


def fnv1a(data: bytes) -> int:
    h = 14695981039346656037
    for b in data:
        h = ((h ^ b) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    return h


def _core_index(core_n: int, edit) -> int:
    tail = N_SCALARS + (N_CONTACT if (core_n - N_SCALARS) % 2 else 0)   # DS_N_CONTACT is odd: the parity tells
    nf = (core_n - tail) // 2
    if nf < 1 or 2 * nf + tail != core_n:
        raise ValueError(f"core state of {core_n} values is not [u, v, {N_SCALARS} scalars (+ {N_CONTACT})]")
    if edit[0] == "angle":
        return edit[1] % nf
    return 2 * nf + SCALAR[edit[1]]


def _native(blob: bytes, edits, desc) -> bytes:
    b = bytearray(blob)
    if b[:8] != NATIVE_MAGIC or len(b) < NATIVE_VAL + 16:
        raise ValueError("not a native state (magic)")
    version, fmi, nv, has_model = struct.unpack_from("<4I", b, 8)
    (total,) = struct.unpack_from("<Q", b, 32)
    if version != 2 or total != len(b) or struct.unpack_from("<Q", b, total - 8)[0] != fnv1a(bytes(b[:-8])):
        raise ValueError(f"native layout version {version} (this fuzzer knows 2) or checksum not FNV-1a")
    core_at = NATIVE_VAL + 8 * nv
    (core_n,) = struct.unpack_from("<q", b, core_at)
    (text_n,) = struct.unpack_from("<Q", b, core_at + 8 + 8 * core_n) if core_at + 16 + 8 * core_n <= total else (-1,)
    if core_at + 8 + 8 * core_n + 8 + text_n + 8 != total:
        raise ValueError("native layout: the core and text lengths do not match the size")
    vr = {v["name"]: v["vr"] for v in desc["variables"]}
    for e in edits:
        if e[0] == "t0":
            struct.pack_into("<d", b, NATIVE_T0, e[1])
        elif e[0] == "constant":
            struct.pack_into("<d", b, NATIVE_VAL + 8 * vr[e[1]], e[2])
        else:
            struct.pack_into("<d", b, core_at + 8 + 8 * _core_index(core_n, e), e[-1])
    struct.pack_into("<Q", b, total - 8, fnv1a(bytes(b[:-8])))
    return bytes(b)


def _python(blob: bytes, edits, desc) -> bytes:
    blob = bytes(blob)
    if blob[:8] != PYTHON_MAGIC:
        raise ValueError("not a pythonfmu state (magic)")
    (n_head,) = struct.unpack_from("<I", blob, 8)
    meta = json.loads(blob[12:12 + n_head])
    n = meta["n"]
    end = 12 + n_head + 8 * max(n, 0)
    if struct.unpack_from("<I", blob, end)[0] != zlib.crc32(blob[:end]):
        raise ValueError("pythonfmu layout: checksum is not CRC-32 over the state")
    core = list(struct.unpack_from(f"<{max(n, 0)}d", blob, 12 + n_head))
    for e in edits:
        if e[0] == "t0":
            meta["t0"] = e[1]
        elif e[0] == "constant":
            # the build's constants (element counts); an output (bit_mode) is not carried: claimed as a constant, it
            # must be refused too
            meta["constants"][e[1]] = int(e[2])
        else:
            core[_core_index(n, e)] = e[-1]
    head = json.dumps(meta).encode()
    data = PYTHON_MAGIC + struct.pack("<I", len(head)) + head + struct.pack(f"<{len(core)}d", *core)
    return data + struct.pack("<I", zlib.crc32(data))


def craft(blob: bytes, case: str, desc) -> bytes:
    """``blob`` with the edits of ``case`` and a valid checksum (ValueError: unknown layout)."""
    edits = CASES[case]
    if bytes(blob[:8]) == NATIVE_MAGIC:
        return _native(blob, edits, desc)
    if bytes(blob[:8]) == PYTHON_MAGIC:
        return _python(blob, edits, desc)
    raise ValueError(f"unknown serialized state (magic {bytes(blob[:8])!r})")
