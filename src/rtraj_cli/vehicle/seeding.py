"""Each sample's generator state, `default_rng([seed, i, ...])`'s, worked out for a chunk at once.

A campaign's sample i draws from `numpy.random.default_rng([S, i])` (`vehicle.dispersion`,
`vehicle.failures`); making that generator costs some 12 us a sample. `pcg64_states`
does numpy's seeding arithmetic on the chunk's arrays instead (1 us a sample), and the
drawing code sets each state into one reused generator.
"""

from __future__ import annotations

import numpy as np

# numpy's SeedSequence (NEP 19; numpy.random.bit_generator) and PCG64's seeding from it
_INIT_A, _MULT_A, _INIT_B, _MULT_B = 0x43B0D7E5, 0x931E8875, 0x8B51F9DD, 0x58F38DED
_MIX_L, _MIX_R = 0xCA01F9DD, 0x4973F715
_POOL_SIZE = 4
_PCG_MULTIPLIER = (2549297995355413924 << 64) + 4865540595714422341
_MASK_128 = (1 << 128) - 1


def _words(value: int) -> list[int]:
    """Return an integer's 32-bit words, least significant first ([0] for 0), as SeedSequence takes it."""
    words = []
    while value:
        words.append(value & 0xFFFFFFFF)
        value >>= 32
    return words or [0]


def pcg64_states(seed: int, indices: list[int], extra: tuple[int, ...] = ()) -> list[dict | None]:
    """Return the bit-generator state of `default_rng([seed, i, *extra])` for each i (None: work
    it out the slow way, for an index of more than 32 bits); extra: 32-bit words (vehicle.failures).

    SeedSequence([seed, i]) hashes the integers' 32-bit words into a pool of four and draws
    PCG64's 128-bit state and increment from it: the same uint32 arithmetic here, on the
    chunk's arrays at once, 1 us a sample against 12 us for a generator made per sample.
    The first sample is checked against numpy's own (should numpy ever change its seeding,
    every sample takes the slow way, with the same results).
    """
    index = np.asarray(indices, dtype=np.uint64)
    if not len(index) or index.max() >= 2**32 or seed < 0:
        return [None] * len(index)
    n = len(index)
    if any(not 0 <= word < 2**32 for word in extra):
        return [None] * len(index)
    entropy = [np.full(n, word, dtype=np.uint32) for word in _words(seed)] + [index.astype(np.uint32)]
    entropy += [np.full(n, word, dtype=np.uint32) for word in extra]
    hash_const = _INIT_A

    def hashmix(value):
        nonlocal hash_const
        value = value ^ np.uint32(hash_const)
        hash_const = (hash_const * _MULT_A) & 0xFFFFFFFF
        value = value * np.uint32(hash_const)
        return value ^ (value >> np.uint32(16))

    def mix(x, y):
        result = np.uint32(_MIX_L) * x - np.uint32(_MIX_R) * y
        return result ^ (result >> np.uint32(16))

    with np.errstate(over="ignore"):
        zeros = np.zeros(n, dtype=np.uint32)
        pool = [hashmix(entropy[i] if i < len(entropy) else zeros) for i in range(_POOL_SIZE)]
        for source in range(_POOL_SIZE):
            for target in range(_POOL_SIZE):
                if source != target:
                    pool[target] = mix(pool[target], hashmix(pool[source]))
        for source in range(_POOL_SIZE, len(entropy)):
            for target in range(_POOL_SIZE):
                pool[target] = mix(pool[target], hashmix(entropy[source]))
        hash_const = _INIT_B
        words = []
        for k in range(8):  # generate_state(4, np.uint64)
            value = pool[k % _POOL_SIZE] ^ np.uint32(hash_const)
            hash_const = (hash_const * _MULT_B) & 0xFFFFFFFF
            value = value * np.uint32(hash_const)
            words.append(value ^ (value >> np.uint32(16)))
    seeds = np.stack(words, axis=1).astype("<u4").view("<u8").astype(np.uint64)
    states = []
    for high, low, inc_high, inc_low in seeds.tolist():  # pcg64_set_seed
        increment = ((((inc_high << 64) | inc_low) << 1) | 1) & _MASK_128
        state = (increment + ((high << 64) | low)) & _MASK_128
        state = (state * _PCG_MULTIPLIER + increment) & _MASK_128
        states.append({"bit_generator": "PCG64", "state": {"state": state, "inc": increment},
                       "has_uint32": 0, "uinteger": 0})  # fmt: skip
    if states[0]["state"] != np.random.PCG64(np.random.SeedSequence([seed, int(index[0]), *extra])).state["state"]:
        return [None] * n
    return states
