#!/usr/bin/python3
"""Read a mocapz archive (format_version 1 to 8, docs/FORMAT.md) with h5py and numpy alone.

The raw arrays need no mocapz code at all:

    import json, h5py
    f = h5py.File("db.mcz.h5", "r")
    print(f.attrs["format"], f.attrs["format_version"], json.loads(f["manifest"][:].tobytes())["totals"])
    m, t = f["motions"], f["motions"]["table"][:]     # format 8: one table row per motion
    for name, frames, fps in zip(m["name"][:], t["frames"], t["fps"]):
        print(name.decode(), frames, fps)
    i = 0                                              # the first motion
    off = list(t["stream_offset"].astype(int)) + [len(m["stream"])]
    stream = m["stream"][off[i]:off[i + 1]]            # its range-coded clips and fix-ups
    cb = f["codebooks"][str(t["codebook"][i])]          # its codebook (one per skeleton topology)
    mean = cb["mean_q"][:].reshape(len(cb["components"]), -1) * cb.attrs["mean_step_cm"]  # C × D, cm
    # formats 1–7: each column a dataset of its own (m["frames"], …; m["stream_offset"] one
    # longer, the last motion's end); formats 1–3: cb["basis_q"][:] * 2.0 ** -(cb.attrs["basis_bits"] - 1), each cluster's p_c × D;
    # format 4 range-codes them (basis_stream): read_codebook below decodes them

Decoding the stream (the range coder of src/codec/entropy.cpp and the walk of
src/codec/streams.cpp; format 6's fix-ups in scripts/mcz_rans.py) is what the rest of this
file does:

    python3 scripts/mcz_read.py ARCHIVE [MOTION]

lists the motions and, for MOTION, its clips and fix-ups. As a module: open_archive,
list_motions, read_manifest, read_settings, read_codebook, read_motion, clip_markers,
motion_markers, root_trajectory.
Marker positions are those the codec fits joint angles to (FORMAT.md "Decoding a motion");
turning them into joint angles (Kabsch per bone) and adding fix-ups is left to mocapz.
"""
import json
import os
import re
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import mcz_rans  # noqa: E402  (format 6's fix-ups, beside this file)

KNOWN_VERSIONS = (1, 2, 3, 4, 5, 6, 7, 8)
DECODE_RUN_FRAMES = 64  # decoder.hpp kDecodeRunFrames
FIXUP_SEGMENT_FRAMES = 1024  # streams.hpp kFixupSegmentFrames (formats 5–6)
MASK32 = 0xFFFFFFFF
PREFIX_BITS = 24  # IntegerContext::kPrefixBits
COEFFICIENT_CONTEXTS = 64  # formats 1–3
COMPONENT_CONTEXTS = 256  # format 4, apart for predicted components
BASIS_ROW_CONTEXTS = 9  # basis_coding.cpp: row 0; later rows by the size of the value above


def _text(value):
    """An HDF5 string (bytes, numpy.bytes_ or str) as str."""
    # Names and paths are the input's bytes (not always UTF-8): undecodable bytes come back as
    # surrogate escapes, and .encode("utf-8", "surrogateescape") gives the bytes again.
    return value.decode("utf-8", "surrogateescape") if isinstance(value, (bytes, np.bytes_)) else str(value)


def open_archive(path):
    """Opens `path` read-only; refuses files that are not mocapz archives of a known version."""
    f = h5py.File(path, "r")
    fmt = _text(f.attrs.get("format", b""))
    version = int(f.attrs.get("format_version", -1))
    if fmt != "mocapz":
        f.close()
        raise ValueError(f"{path}: not a mocapz archive (format attribute is {fmt!r})")
    if version not in KNOWN_VERSIONS:
        f.close()
        raise ValueError(f"{path}: format_version {version} is not one this reader knows "
                         f"({', '.join(map(str, KNOWN_VERSIONS))}); use a newer mcz_read.py")
    return f


def read_settings(f):
    """The root `settings` attribute (key=value lines) as a dict of numbers."""
    out = {}
    for line in _text(f.attrs["settings"]).splitlines():
        if "=" in line:
            key, value = line.split("=", 1)
            out[key] = float(value) if any(c in value for c in ".eE") else int(value)
    return out


def read_manifest(f):
    """The /manifest dataset (UTF-8 JSON bytes) as a dict."""
    return json.loads(f["manifest"][:].tobytes().decode())


def motion_columns(f, names):
    """{name: array} of /motions' per-motion columns: format 8 keeps them in /motions/table,
    formats 1–7 each in a dataset of its own. stream_offset has one more entry, the end."""
    m = f["motions"]
    if int(f.attrs["format_version"]) < 8:
        return {k: m[k][:] for k in names}
    table = m["table"][:]
    cols = {k: table[k] for k in names if k != "name"}
    if "name" in names:
        cols["name"] = m["name"][:]
    if "stream_offset" in names:
        cols["stream_offset"] = np.append(cols["stream_offset"], len(m["stream"]))
    return cols


def list_motions(f):
    """One dict per motion row: index, name, frames, fps, format, codebook, stored max error."""
    cols = motion_columns(f, ("name", "frames", "fps", "format", "codebook", "error_max_cm"))
    return [{"index": i, "name": _text(cols["name"][i]), "frames": int(cols["frames"][i]),
             "fps": float(cols["fps"][i]), "format": ("AMC", "BVH")[int(cols["format"][i])],
             "codebook": int(cols["codebook"][i]), "max_error_cm": float(cols["error_max_cm"][i])}
            for i in range(len(cols["name"]))]


def parse_topology(key):
    """A codebook's `topology` attribute ("asf;root<-1:txtytz...;bone<parent:dofs...") as
    (format, [(bone name, parent, [dof names])])."""
    fmt, _, rest = key.partition(";")
    bones = [(name, int(parent), re.findall(r"[tr][xyz]|l", dofs))
             for name, parent, dofs in re.findall(r"([^;]*)<(-?\d+):((?:[tr][xyz]|l)*)(?:;|$)", rest)]
    return fmt, bones


def read_codebook(f, t):
    """Codebook t: its attributes, bones, marker count M, and per cluster c the mean (D floats,
    cm) and basis (p_c × D floats), dequantised in float32 as the C++ does (model.cpp)."""
    g = f["codebooks"][str(t)]
    cb = {k: (_text(v) if isinstance(v, (bytes, np.bytes_, str)) else v.item()) for k, v in g.attrs.items()}
    cb["format"], cb["bones"] = parse_topology(cb["topology"])
    turning = sum(1 for k, (_, _, dofs) in enumerate(cb["bones"]) if k == 0 or any(d[0] == "r" for d in dofs))
    # ASF bones below the root with tx ty tz: their start is a marker of its own (fk.hpp).
    starts = sum(1 for k, (_, _, dofs) in enumerate(cb["bones"])
                 if cb["format"] == "asf" and k > 0 and any(d[0] == "t" for d in dofs))
    cb["markers"] = M = len(cb["bones"]) + starts + 2 * turning
    D = cb["dimension"]
    if D != 12 * M:
        raise ValueError(f"codebook {t}: dimension {D} is not 12 × {M} markers")
    comps = g["components"][:].astype(int)
    cb["components"] = comps
    # Formats 5–6: where each fix-up segment's probabilities start (format 5: streams.cpp
    # start_fixups, P(0) × 128; format 6: cumulative steps per distribution, fixup_coding.cpp).
    scale = 16 if int(f.attrs["format_version"]) == 5 else 1
    cb["fixup_priors"] = [int(q) * scale for q in g["fixup_priors"][:]] if "fixup_priors" in g else None
    cb["means"] = (g["mean_q"][:].reshape(len(comps), D) * cb["mean_step_cm"]).astype(np.float32)
    scale = 2.0 ** -(cb["basis_bits"] - 1)
    if "basis_stream" in g:  # format 4: range-coded, per component its shift and prediction flag
        first = np.concatenate([[0], np.cumsum(comps)])
        shifts, predicted = g["basis_shift"][:].astype(int), g["coefficient_predicted"][:].astype(int)
        offsets, stream = g["basis_stream_offset"][:].astype(int), g["basis_stream"][:]
        rows = 4 if cb["bezier"] else cb["clip_frames"]
        cb["predicted"] = [predicted[first[c]:first[c + 1]] for c in range(len(comps))]
        streams = 2 if int(f.attrs["format_version"]) >= 7 else 1  # format 7: 2 interleaved streams
        cb["bases"] = [(_read_basis(stream[offsets[c]:offsets[c + 1]], comps[c], D, rows,
                                    shifts[first[c]:first[c + 1]], streams) * scale).astype(np.float32)
                       for c in range(len(comps))]
        return cb
    basis = (g["basis_q"][:] * scale).astype(np.float32)
    ends = np.concatenate([[0], np.cumsum(comps * D)])
    cb["bases"] = [basis[ends[c]:ends[c + 1]].reshape(comps[c], D) for c in range(len(comps))]
    cb["predicted"] = [np.zeros(p, dtype=int) for p in comps]
    return cb


BASIS_CLASSES = 17  # basis_coding.cpp: class n = bit_width(|v|) of a coded value, 1..17
BASIS_SYMBOLS = 1 + 2 * BASIS_CLASSES  # 0; +class; −class
BASIS_MAX_CODE = 12


def _basis_context(row, above):
    """basis_coding.cpp context_of: row 0, else 1 + min(7, bit_width(|value above|))."""
    return 0 if row == 0 else 1 + min(7, int(abs(int(above))).bit_length())


def _bit_windows(data):
    """window(w)[i] = the w bits of `data` from bit i (MSB first, zeros past the end), as integers."""
    bits = np.unpackbits(np.frombuffer(bytes(data), dtype=np.uint8))
    bits = np.concatenate([bits, np.zeros(64, dtype=np.uint8)])
    def window(width):
        out = np.zeros(len(bits) - 32, dtype=np.int64)
        for k in range(width):
            out = (out << 1) | bits[k:k + len(out)]
        return out
    return window


def _read_basis(data, p, D, rows, shifts, streams):
    """src/codec/basis_coding.cpp read_basis_stream: a static prefix code, MSB first. Header:
    per context (BASIS_ROW_CONTEXTS) the code length of each symbol, a nibble each (18 bytes);
    canonical codes (shorter first, then by symbol). Then the entries in `streams` streams
    (format 7: 2, the first one's byte length as uint32 after the header; formats 4–6: one):
    component j in stream j mod streams, per row, per entry a symbol (0, or ±class n) and n−1
    extra bits below the leading one; row 0's value is the coded one, a later row's the row
    above plus it; entries are the values times 2^shift. Format 7 stores no bytes at all for a
    cluster without components."""
    if p == 0 and streams > 1:
        if len(data):
            raise ValueError("corrupt basis stream: bytes for a cluster without components")
        return np.zeros((0, D), dtype=np.int64)
    header = BASIS_ROW_CONTEXTS * ((BASIS_SYMBOLS + 1) // 2)
    w4 = _bit_windows(data[:header])(4)
    pos, tables = 0, []
    for _ in range(BASIS_ROW_CONTEXTS):
        lengths = []
        for _ in range(2 * ((BASIS_SYMBOLS + 1) // 2)):
            lengths.append(int(w4[pos]))
            pos += 4
        lengths = lengths[:BASIS_SYMBOLS]
        table, code = [None] * (1 << BASIS_MAX_CODE), 0
        for length in range(1, BASIS_MAX_CODE + 1):
            for sym in range(BASIS_SYMBOLS):
                if lengths[sym] == length:
                    free = BASIS_MAX_CODE - length
                    for k in range(1 << free):
                        table[(code << free) + k] = (sym, length)
                    code += 1
            code <<= 1
        tables.append(table)
    at = header + 4 * (streams - 1)
    sizes = [int.from_bytes(bytes(data[header + 4 * k:header + 4 * k + 4]), "little") for k in range(streams - 1)]
    sizes.append(len(data) - at - sum(sizes))
    if min(sizes) < 0:
        raise ValueError("corrupt basis stream: a stream longer than the bytes")
    out = np.zeros((p, D), dtype=np.int64)
    width = D // rows
    for s, size in enumerate(sizes):
        window = _bit_windows(data[at:at + size])
        at += size
        w12, w16, pos = window(BASIS_MAX_CODE), window(16), 0
        for j in range(s, p, streams):
            above = [0] * width
            for r in range(rows):
                row = []
                for i in range(width):
                    entry = tables[_basis_context(r, above[i])][int(w12[pos])]
                    if entry is None:
                        raise ValueError("corrupt basis stream: no such code")
                    sym, length = entry
                    pos += length
                    value = 0
                    if sym:
                        n = sym - BASIS_CLASSES if sym > BASIS_CLASSES else sym
                        m = (1 << (n - 1)) | (int(w16[pos]) >> (17 - n) if n > 1 else 0)
                        pos += n - 1
                        value = -m if sym > BASIS_CLASSES else m
                    row.append((above[i] if r else 0) + value)
                out[j, r * width:(r + 1) * width] = np.array(row, dtype=np.int64) << int(shifts[j])
                above = row
    return out


def _context():
    """An IntegerContext: [zero, sign, prefix[24], suffix[24]], probabilities of a 0 out of 2^11."""
    return [1024] * (2 + 2 * PREFIX_BITS)


class RangeDecoder:
    """src/codec/entropy.cpp RangeDecoder: LZMA's binary range decoder, 11-bit adaptive
    probabilities (shift 5), 32-bit range and code. Reading past the end is an error."""

    def __init__(self, data):
        self.data, self.pos, self.range, self.code = bytes(data), 0, MASK32, 0
        for _ in range(5):
            self.code = ((self.code << 8) | self._next()) & MASK32

    def _next(self):
        if self.pos >= len(self.data):
            raise ValueError("corrupt stream: truncated")
        self.pos += 1
        return self.data[self.pos - 1]

    def _normalise(self):
        while self.range < (1 << 24):
            self.range = (self.range << 8) & MASK32
            self.code = ((self.code << 8) | self._next()) & MASK32

    def bit(self, probs, i):
        """Decodes one bit with probability probs[i] (of a 0) and adapts it in place."""
        p = probs[i]
        bound = (self.range >> 11) * p
        if self.code < bound:
            self.range, probs[i], b = bound, p + ((2048 - p) >> 5), 0
        else:
            self.code, self.range, probs[i], b = self.code - bound, self.range - bound, p - (p >> 5), 1
        self._normalise()
        return b

    def direct(self, bits):
        """decode_direct: `bits` equiprobable bits, most significant first."""
        value = 0
        for _ in range(bits):
            self.range >>= 1
            b = 1 if self.code >= self.range else 0
            self.code -= self.range * b
            value = (value << 1) | b
            self._normalise()
        return value

    def integer(self, ctx):
        """decode_integer: zero flag, sign, n = floor(log2 |v|) in unary, the bit below the
        leading one (context by n), then n−1 direct bits."""
        if self.bit(ctx, 0) == 0:
            return 0
        negative = self.bit(ctx, 1) == 1
        n = 0
        while n < PREFIX_BITS and self.bit(ctx, 2 + n) == 1:
            n += 1
        if n >= PREFIX_BITS:
            raise ValueError("corrupt stream: integer prefix too long")
        magnitude = 1
        if n > 0:
            magnitude = (magnitude << 1) | self.bit(ctx, 2 + PREFIX_BITS + n)
            if n > 1:
                magnitude = (magnitude << (n - 1)) | self.direct(n - 1)
        return -magnitude if negative else magnitude


def clip_count(frames, clip_frames):
    """src/codec/clips.cpp clip_count: ceil((frames − 1)/(L − 1)), at least 1."""
    return 1 if frames <= 1 else (frames - 1 + clip_frames - 2) // (clip_frames - 1)


def _find(f, name):
    """A motion row by name or by the part after its last '/' (like mocapz extract --motion)."""
    rows = list_motions(f)
    exact = [r for r in rows if r["name"] == name]
    tail = [r for r in rows if r["name"].endswith("/" + name)]
    if exact or len(tail) == 1:
        return (exact or tail)[0]
    raise KeyError(f"no motion {name!r}" if not tail else f"motion {name!r} is ambiguous")


def _read_constants(dec, bones):
    """Format 2: the channels constant over the motion (streams.cpp code_constants), as
    {channel index: value}, where value "usual" is the channel's rest value (a BVH position
    channel its OFFSET, anything else 0) and a float is the stored value."""
    fixed_ctx, usual_ctx, sign_ctx = [[1024, 1024], [1024, 1024]], [1024, 1024], [1024]
    exponent_ctx, length_ctx = _context(), _context()
    constants, previous, c = {}, 0, 0
    for _, _, dofs in bones:
        for dof in dofs:
            kind = 1 if dof[0] == "r" else 0
            previous = dec.bit(fixed_ctx[kind], previous)
            if previous:
                if dec.bit(usual_ctx, kind):
                    constants[c] = "usual"
                else:  # the shortest decimal: sign, exponent, mantissa bit length, its bits
                    negative = dec.bit(sign_ctx, 0)
                    exponent = dec.integer(exponent_ctx)
                    length = dec.integer(length_ctx)
                    if not 0 <= length <= 57:
                        raise ValueError("corrupt motion stream: constant channel")
                    m, left = (1 if length > 0 else 0), length - 1
                    while left > 0:
                        bits = min(left, 32)
                        left -= bits
                        m = (m << bits) | dec.direct(bits)
                    constants[c] = float(f"{'-' if negative else ''}{m}e{exponent}")
            c += 1
    return constants


def _read_run_branches(dec, fmt, bones, constants, frames):
    """Format 3: per decode run and bone with free rotation channels, the branch its run takes
    (streams.cpp code_run_branches), as {(run, bone): (flip, {channel: whole turns})} for the
    runs that have one."""
    some_ctx, flip_ctx, turn_ctx = [1024], [1024], _context()
    runs = (frames + DECODE_RUN_FRAMES - 1) // DECODE_RUN_FRAMES
    branches, first = {}, 0
    for k, (_, _, dofs) in enumerate(bones):
        channels = [first + i for i, d in enumerate(dofs) if d[0] == "r"]
        names = [d for d in dofs if d[0] == "r"]
        first += len(dofs)
        if fmt == "asf":
            channels.reverse()  # matrix order
        free = [c for c in channels if c not in constants]
        if not free:
            continue
        may_flip = len(channels) == 3 and len(set(names)) == 3 and len(free) == 3
        for run in range(runs):
            if not dec.bit(some_ctx, 0):
                continue
            flip = bool(dec.bit(flip_ctx, 0)) if may_flip else False
            branches[(run, k)] = (flip, {c: dec.integer(turn_ctx) for c in free})
    return branches


def read_motion(f, name, codebook=None):
    """Decodes a motion's stream (streams.cpp code_motion then code_fixups). Returns a dict:
    clusters [clips], anchors [clips × 3] (x_cm, z_cm, yaw_deg), coefficients (per clip a
    float array, cm), fixups [(frame, bone, [integer deltas per dof])], constants (format 2:
    {channel: value or "usual"}), run_branches (format 3: see _read_run_branches), the row's
    fields, and
    stream_bytes / stream_read (equal for a well-formed stream)."""
    row = _find(f, name)
    settings = read_settings(f)
    cb = codebook or read_codebook(f, row["codebook"])
    off = motion_columns(f, ("stream_offset",))["stream_offset"][row["index"]:row["index"] + 2].astype(int)
    stream = f["motions"]["stream"][off[0]:off[1]].tobytes()
    fmt = int(f.attrs["format_version"])
    head_start, head_end = 0, len(stream)
    if fmt >= 5:  # the head's length (LEB128), the head, then the fix-up segments
        head_len, shift = 0, 0
        while True:
            b = stream[head_start]
            head_start += 1
            head_len |= (b & 0x7F) << shift
            shift += 7
            if not b & 0x80:
                break
        head_end = head_start + head_len
    dec = RangeDecoder(stream[head_start:head_end])
    clips = clip_count(row["frames"], cb["clip_frames"])
    constants, refinement = {}, 0
    if int(f.attrs["format_version"]) >= 2:
        constants = _read_constants(dec, cb["bones"])
        refinement = dec.integer(_context())  # fix-up steps halved this many times
    cluster_ctx, anchor_ctx = _context(), [_context() for _ in range(3)]
    coefficient_ctx = [_context() for _ in range(COEFFICIENT_CONTEXTS)]
    component_ctx = [[_context() for _ in range(COMPONENT_CONTEXTS)] for _ in range(2)]  # format 4
    clusters, anchor_q, coefficients, previous, last_q = [], [], [], [0, 0, 0], None
    for _ in range(clips):
        cid = dec.integer(cluster_ctx)
        if not 0 <= cid < len(cb["components"]):
            raise ValueError(f"corrupt motion stream: cluster id {cid}")
        previous = [previous[q] + dec.integer(anchor_ctx[q]) for q in range(3)]
        p = cb["components"][cid]
        if fmt >= 4:  # a predicted component after a clip of the same cluster: the change from its value
            same = bool(clusters) and clusters[-1] == cid
            q = []
            for j in range(p):
                kind = 1 if same and cb["predicted"][cid][j] else 0
                q.append((last_q[j] if kind else 0) + dec.integer(component_ctx[kind][min(j, COMPONENT_CONTEXTS - 1)]))
        else:
            q = [dec.integer(coefficient_ctx[min(j, COEFFICIENT_CONTEXTS - 1)]) for j in range(p)]
        last_q = q
        clusters.append(cid)
        anchor_q.append(previous)
        coefficients.append(np.array(q, dtype=np.float64) * cb["coefficient_step_cm"])
    run_branches = {}
    if int(f.attrs["format_version"]) >= 3:
        run_branches = _read_run_branches(dec, cb["format"], cb["bones"], constants, row["frames"])
    # Fix-ups, frame by frame, each probability chosen by what the previous frame had; format
    # 5 in segments of FIXUP_SEGMENT_FRAMES, each its own range coder starting from the priors.
    bones = cb["bones"]
    offsets = np.concatenate([[0], np.cumsum([len(d) for _, _, d in bones])]).astype(int)
    nb, nc = max(1, len(bones)), max(1, int(offsets[-1]))
    fixups = []

    def read_fixups(dec, begin, end, priors):
        pr = priors or [1024] * (2 + 2 * nb + 2 * nc * len(_context()))
        frame_ctx = pr[0:2]
        bone_ctx = [pr[2 + 2 * k:4 + 2 * k] for k in range(nb)]
        w, base = len(_context()), 2 + 2 * nb
        value_ctx = [[pr[base + (2 * c + h) * w:base + (2 * c + h + 1) * w] for h in range(2)] for c in range(nc)]
        last, last_any = [None] * len(bones), 0
        for frame in range(begin, end):
            here = [None] * len(bones)
            any_fixed = dec.bit(frame_ctx, last_any)
            if any_fixed:
                for k, (_, _, dofs) in enumerate(bones):
                    if not dofs:
                        continue
                    had = 0 if last[k] is None else 1
                    if not dec.bit(bone_ctx[k], had):
                        continue
                    here[k] = [(last[k][i] if had else 0) + dec.integer(value_ctx[offsets[k] + i][had])
                               for i in range(len(dofs))]
                    fixups.append((frame, k, here[k]))
            last, last_any = here, any_fixed

    if fmt >= 5:
        segments = (row["frames"] + FIXUP_SEGMENT_FRAMES - 1) // FIXUP_SEGMENT_FRAMES
        length_ctx = _context()
        lengths = [dec.integer(length_ctx) for _ in range(segments)]
        start = head_end
        for s, n in enumerate(lengths):
            begin = s * FIXUP_SEGMENT_FRAMES
            end = min(row["frames"], begin + FIXUP_SEGMENT_FRAMES)
            if fmt >= 6:
                mcz_rans.read_segment(stream[start:start + n], bones, offsets, begin, end, cb["fixup_priors"], fixups)
            else:
                read_fixups(RangeDecoder(stream[start:start + n]), begin, end, cb["fixup_priors"])
            start += n
        stream_read = start
    else:
        read_fixups(dec, 0, row["frames"], None)
        stream_read = dec.pos
    anchors = np.array(anchor_q, dtype=np.float64).reshape(-1, 3)
    anchors *= [settings["anchor_step_cm"], settings["anchor_step_cm"], settings["anchor_yaw_step_deg"]]
    return dict(row, format_version=fmt, clip_frames=cb["clip_frames"], constants=constants, fixup_refinement=refinement,
                run_branches=run_branches, clusters=np.array(clusters), anchors=anchors,
                coefficients=coefficients, fixups=fixups, stream_bytes=int(off[1] - off[0]),
                stream_read=stream_read)


def yaw_rotation(yaw_deg):
    """src/codec/clips.cpp yaw_rotation: turn about +y."""
    r = np.radians(yaw_deg)
    return np.array([[np.cos(r), 0, np.sin(r)], [0, 1, 0], [-np.sin(r), 0, np.cos(r)]])


def bernstein(L):
    """L × 4 cubic Bernstein matrix at t = i/(L−1) (bezier.cpp)."""
    t = np.arange(L) / (L - 1)
    u = 1 - t
    return np.stack([u ** 3, 3 * u * u * t, 3 * u * t * t, t ** 3], axis=1)


def clip_markers(codebook, motion, c):
    """Clip c's L × M × 3 marker positions in world cm (frames c(L−1) … c(L−1)+L−1; those at
    or past the motion's end are padding). x = mean + basis·coefficients (float32, as the
    C++), 4 control points of M markers, Bernstein samples, then Ry(yaw)·p + (x, 0, z)."""
    k = motion["clusters"][c]
    coef = motion["coefficients"][c].astype(np.float32)
    x = (codebook["means"][k] + coef @ codebook["bases"][k]).astype(np.float64)
    control = x.reshape(4, codebook["markers"], 3)
    samples = np.einsum("ij,jmk->imk", bernstein(codebook["clip_frames"]), control)
    ax, az, yaw = motion["anchors"][c]
    return samples @ yaw_rotation(yaw).T + np.array([ax, 0.0, az])


def motion_markers(codebook, motion):
    """frames × M × 3 markers of the whole motion: clips placed end to end, a boundary frame
    shared by two clips the average of both (format 5: the later clip's when neither has a
    non-zero coefficient), padding dropped (decoder.cpp)."""
    frames, L = motion["frames"], codebook["clip_frames"]
    total = np.zeros((frames, codebook["markers"], 3))
    count = np.zeros(frames)
    mean_only = [not np.any(motion["coefficients"][c]) for c in range(len(motion["clusters"]))]
    for c in range(len(motion["clusters"])):
        first = c * (L - 1)
        n = min(L, frames - first)
        markers = clip_markers(codebook, motion, c)[:n]
        if motion.get("format_version", 1) >= 5 and c > 0 and mean_only[c] and mean_only[c - 1]:
            total[first] = 0  # the shared frame is this clip's alone
            count[first] = 0
        total[first:first + n] += markers
        count[first:first + n] += 1
    return total / count[:, None, None]


def root_trajectory(f, codebook, motion):
    """frames × 3 root position, cm: marker 0 (the root's point) plus the root's translation
    fix-ups. A translation step is fixup_step_fraction · tolerance_cm in cm (formats 1–3: (1 − fixup_trigger_fraction) · tolerance_cm / 4)
    (fixups.cpp fixup_steps), so this is the decoded root exactly, without any skeleton."""
    s = read_settings(f)
    fraction = s.get("fixup_step_fraction", 0)  # format 4; formats 1–3 a quarter of the slack
    step_cm = fraction * s["tolerance_cm"] if fraction > 0 else (1 - s["fixup_trigger_fraction"]) * s["tolerance_cm"] / 4
    step_cm /= 2 ** motion.get("fixup_refinement", 0)
    root = motion_markers(codebook, motion)[:, 0].copy()
    for frame, bone, deltas in motion["fixups"]:
        if bone == 0:
            for dof, d in zip(codebook["bones"][0][2], deltas):
                if dof[0] == "t":
                    root[frame, "xyz".index(dof[1])] += d * step_cm
    return root


def main(argv):
    if len(argv) not in (2, 3):
        print(__doc__.split("\n\n")[0] + "\nusage: mcz_read.py ARCHIVE [MOTION]", file=sys.stderr)
        return 2
    try:
        return _show(argv)
    except (OSError, ValueError, KeyError) as e:
        print(f"mcz_read: error: {e}", file=sys.stderr)
        return 1


def _show(argv):
    with open_archive(argv[1]) as f:
        print(f"{'motion':<24} {'frames':>7} {'fps':>7} {'format':>6} {'max cm':>7}")
        for r in list_motions(f):
            print(f"{r['name']:<24} {r['frames']:>7} {r['fps']:>7.2f} {r['format']:>6} {r['max_error_cm']:>7.3f}")
        if len(argv) == 3:
            m = read_motion(f, argv[2])
            a = m["anchors"][0]
            print(f"\n{m['name']}: {len(m['clusters'])} clips of {m['clip_frames']} frames, {m['stream_bytes']} bytes")
            print(f"clip 0: cluster {m['clusters'][0]}, anchor x {a[0]:.2f} cm, z {a[1]:.2f} cm, yaw {a[2]:.3f} deg")
            print("  first coefficients (cm):", " ".join(f"{v:.2f}" for v in m["coefficients"][0][:5]))
            print(f"fix-ups: {len(m['fixups'])}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
