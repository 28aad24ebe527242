"""PCG32 (XSH-RR 64/32) exactly as common/include/cov/rng.h: the same
seed and stream give the same numbers as the C cores."""

M64 = (1 << 64) - 1
MULT = 6364136223846793005

STREAM_STARTS = 1
STREAM_SHARED = 2
STREAM_EVAL = 3


class Pcg32:
    __slots__ = ("state", "inc")

    def __init__(self, state=0, inc=1):
        self.state = state & M64
        self.inc = inc & M64

    @classmethod
    def seeded(cls, seed, stream):
        """pcg32_srandom_r (cov_rng_seed)."""
        r = cls(0, ((stream << 1) | 1) & M64)
        r.next()
        r.state = (r.state + seed) & M64
        r.next()
        return r

    def copy(self):
        return Pcg32(self.state, self.inc)

    def pair(self):
        return (self.state, self.inc)

    def next(self):
        old = self.state
        self.state = (old * MULT + self.inc) & M64
        xs = (((old >> 18) ^ old) >> 27) & 0xFFFFFFFF
        rot = old >> 59
        return ((xs >> rot) | (xs << ((32 - rot) & 31))) & 0xFFFFFFFF

    def below(self, bound):
        """Uniform in [0, bound) without modulo bias (cov_rng_below)."""
        threshold = ((1 << 32) - bound) % bound
        while True:
            v = self.next()
            if v >= threshold:
                return v % bound

    def uniform(self):
        """Uniform double in [0, 1) with 53 bits (cov_rng_uniform)."""
        hi = self.next() >> 5
        lo = self.next() >> 6
        return ((hi << 26) | lo) * (1.0 / 9007199254740992.0)
