"""Format 6's fix-up segments for scripts/mcz_read.py: the adaptive distributions and the two
interleaved rANS states of src/codec/rans.hpp, and the walk of src/codec/fixup_coding.cpp
(docs/FORMAT.md "Fix-ups, format 6"). Integers only, as in the C++: the same symbols."""
from bisect import bisect_right

TOTAL_BITS = 15
TOTAL = 1 << TOTAL_BITS  # SymbolCdf::kTotal
MIN_FREQUENCY = 4  # SymbolCdf::kMinFrequency
ADAPT_SHIFT = 6  # SymbolCdf::kAdaptShift
PRIOR_UNIT = 128  # SymbolCdf::kPriorUnit
STATE_LOW = 1 << 16  # RansReader::kLow
ESCAPE_CLASS, ESCAPE_BASE = 7, 65  # fixup_coding.cpp


class SymbolCdf:
    """rans.hpp SymbolCdf: bounds edge[0 … size] of 2^15, adapted after each symbol."""

    def __init__(self, size, priors=None):
        spread = TOTAL - size * MIN_FREQUENCY
        self.size = size
        self.edge = [i * MIN_FREQUENCY + spread * i // size for i in range(size)] + [TOTAL]
        if priors is not None:
            for i in range(1, size):
                self.edge[i] = i * MIN_FREQUENCY + PRIOR_UNIT * priors[i - 1]

    def adapt(self, symbol):
        above = TOTAL - self.size * MIN_FREQUENCY
        for i in range(1, self.size):
            target = i * MIN_FREQUENCY + (above if i > symbol else 0)
            self.edge[i] += (target - self.edge[i]) >> ADAPT_SHIFT  # floor, as C++'s arithmetic shift


class RansDecoder:
    """rans.hpp RansReader: two 32-bit states read from the segment's first 8 bytes, symbols
    taken from them in turn, 16-bit words read little-endian as a state falls below 2^16."""

    def __init__(self, data):
        self.data, self.pos, self.turn = bytes(data), 0, 0
        self.state = []
        for _ in range(2):
            low = self._word()
            self.state.append(low | self._word() << 16)

    def _word(self):
        if self.pos + 2 > len(self.data):
            raise ValueError("corrupt stream: truncated fix-ups")
        self.pos += 2
        return self.data[self.pos - 2] | self.data[self.pos - 1] << 8

    def _put(self, x):
        self.state[self.turn] = (x << 16 | self._word()) if x < STATE_LOW else x
        self.turn ^= 1

    def symbol(self, cdf):
        x = self.state[self.turn]
        slot = x & (TOTAL - 1)
        s = bisect_right(cdf.edge, slot, 0, cdf.size) - 1
        start = cdf.edge[s]
        self._put(((cdf.edge[s + 1] - start) * (x >> TOTAL_BITS) + slot - start) & 0xFFFFFFFF)
        cdf.adapt(s)
        return s

    def bits(self, count):
        """`count` equiprobable bits, 15 at a time, the most significant first."""
        value = 0
        while count > 0:
            n = min(count, TOTAL_BITS)
            count -= n
            x, shift = self.state[self.turn], TOTAL_BITS - n
            slot = x & (TOTAL - 1)
            self._put(((x >> TOTAL_BITS) << shift) + (slot & ((1 << shift) - 1)))
            value = (value << n) | (slot >> shift)
        return value

    def finished(self):
        return self.pos == len(self.data) and self.state == [STATE_LOW, STATE_LOW]


def _groups(dofs):
    """fixup_coding.hpp: a bone's dof groups of three, and each group's number of symbols."""
    return [(1 if g == 0 else 0) + (1 << min(3, dofs - 3 * g)) for g in range((dofs + 2) // 3)]


def _change(dec, cdf):
    s = dec.symbol(cdf)
    c = s >> 1
    if c == ESCAPE_CLASS:
        length = dec.bits(6)
        if length > 32:
            raise ValueError("corrupt stream: fix-up change")
        m = dec.bits(length) + ESCAPE_BASE
    elif c >= 2:
        m = (1 << (c - 1)) + 1 + dec.bits(c - 1)
    else:
        m = c + 1
    return -m if s & 1 else m


def read_segment(data, bones, offsets, begin, end, priors, fixups):
    """Frames [begin, end) of one segment, appended to fixups as (frame, bone, [deltas])."""
    supply = iter(priors) if priors is not None else None  # each prior's step up from the one before

    def cdf(n):
        if not supply:
            return SymbolCdf(n)
        steps = [next(supply) for _ in range(n - 1)]
        return SymbolCdf(n, [sum(steps[:i + 1]) for i in range(n - 1)])

    dofs = [len(d) for _, _, d in bones]
    frame_cdf = [cdf(2), cdf(2)]
    group_cdf = {(k, g): [cdf(n) for _ in range(n)] for k in range(len(bones)) for g, n in enumerate(_groups(dofs[k]))}
    change_cdf = [[cdf(16) for _ in range(4)] for _ in range(int(offsets[-1]))]
    dec = RansDecoder(data)
    last_any, before, before_context, values = 0, {}, {}, {}
    for frame in range(begin, end):
        last_any = dec.symbol(frame_cdf[last_any])
        if not last_any:
            before, before_context = {}, {}
            continue
        now, now_context = {}, {}
        for k in range(len(bones)):  # every bone's group symbols, then every fixed bone's changes
            if not dofs[k]:
                continue
            now[k, 0] = dec.symbol(group_cdf[k, 0][before.get((k, 0), 0)])
            for g in range(1, len(_groups(dofs[k])) if now[k, 0] else 0):
                now[k, g] = dec.symbol(group_cdf[k, g][before.get((k, g), 0)])
        for k in range(len(bones)):
            if not dofs[k] or now[k, 0] == 0:
                continue
            had = before.get((k, 0), 0) != 0
            mask = now[k, 0] - 1
            for g in range(1, len(_groups(dofs[k]))):
                mask |= now[k, g] << (3 * g)
            deltas = []
            for q in range(dofs[k]):
                c = int(offsets[k]) + q
                v = _change(dec, change_cdf[c][1 + before_context.get(c, 0) if had else 0]) if mask >> q & 1 else 0
                now_context[c] = 0 if v == 0 else 1 if -2 <= v <= 2 else 2
                deltas.append((values[k][q] if had else 0) + v)
            values[k] = deltas
            fixups.append((frame, k, deltas))
        before, before_context = now, now_context
    if not dec.finished():
        raise ValueError("corrupt stream: a fix-up segment that does not end where its coder does")
