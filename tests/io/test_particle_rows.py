"""Particle row copies (ghost exchange, spatial sort) against numpy indexing: bit-exact for
every field, including 64-bit particle IDs that do not fit a float's mantissa, and the local
part survives every change of the ghost region."""
import numpy as np

from gdsph_cli.particles import Particles

FEATURES = {"fa", "av_switch", "diffusion", "mhd", "cleaning", "tensile"}


def _filled(n, rng):
    p = Particles(n, FEATURES)
    for k, a in p.arrays.items():
        if a.dtype == np.int64:
            a[...] = rng.integers(-2**62, 2**62, size=a.shape)
        else:
            a[...] = rng.standard_normal(a.shape)
    return p


def test_pack_unpack_reorder_resize_are_bit_exact():
    rng = np.random.default_rng(7)
    n = 1000
    p = _filled(n, rng)
    ref = {k: a.copy() for k, a in p.arrays.items()}
    perm = rng.permutation(n)
    p.reorder(perm)
    for k in ref:
        assert np.array_equal(p.arrays[k], ref[k][perm]), k
    ref = {k: a.copy() for k, a in p.arrays.items()}
    for ng in (300, 120, 500, 0, 260):        # grow, shrink, grow past the headroom, none
        p.resize_ghosts(ng)
        idx = rng.integers(0, n, size=ng)
        p.unpack(p.pack(idx), n)
        for k in ref:
            a = p.arrays[k]
            assert a.shape[0] == n + ng, k
            assert np.array_equal(a[:n], ref[k]), k
            assert np.array_equal(a[n:], ref[k][idx]), k
        p.drop_ghosts()
        assert all(a.shape[0] == n for a in p.arrays.values())
