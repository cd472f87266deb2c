"""The diffusion time-step (physics.md 9.2): dt_a = 2 eta_diff h_a^2 / (kappa_max rho_a), with
kappa_max over every pair of a (`time.diffusion_dt_pairs: all`, as GASOLINE) or over its gather
pairs only (`gather`), against the same criterion evaluated here in numpy from the pass's own h,
rho and D (so the pair sets, not the kernels, are what is tested)."""
import numpy as np
import pytest

from gdsph_cli import config as config_mod
from gdsph_cli.scheme import Scheme
from gdsph_cli.solver import Solver

ETA = 1e-6          # small enough that the diffusion limit binds for every particle


def _run(pairs):
    rng = np.random.default_rng(4)
    # a dense clump (h ~ 0.06) inside a sparse halo (h up to ~1): the halo's scatter pairs
    # reach into the clump, as the surface of the Evrard sphere reached into its shock
    n_in, n_out = 600, 300
    r = np.concatenate([0.3 * rng.random(n_in) ** (1 / 3), 0.5 + 2.0 * rng.random(n_out)])
    d = rng.normal(size=(n_in + n_out, 3))
    pos = 5.0 + (r / np.linalg.norm(d, axis=1))[:, None] * d
    n = len(pos)
    cfg = config_mod.config_from_dict(
        {"ic": {"file": "unused.h5"}, "sph": {"kernel": "cubic", "neighbours": 58},
         "diffusion": {"thermal": True}, "time": {"eta_diff": ETA, "diffusion_dt_pairs": pairs}},
        "<diffusion dt>", check_files=False)
    sch = Scheme.from_config(cfg)
    p = sch.new_particles(n)
    p.pos[:] = pos
    p.vel[:] = 0.3 * rng.normal(size=(n, 3))          # shear: D = h^2 |S| > 0 everywhere
    p.vpred[:] = p.vel
    p.mass[:] = 1.0 / n
    p.h[:] = 0.3
    p.u[:] = p.upred[:] = 1.0
    Solver(cfg, p, np.full(3, 10.0), np.zeros(3, dtype=bool), scheme=sch).compute_rates(0.0, sort=False)
    return cfg, p, n


def _expected(cfg, p, n, gather_only):
    x, h, rho, D = p.pos[:n], p.h[:n], p.rho[:n], p.Dturb[:n]
    r2 = np.sum((x[:, None, :] - x[None, :, :]) ** 2, axis=-1)
    H2 = 4.0 * h * h
    pair = (r2 < H2[:, None]) if gather_only else (r2 < np.maximum(H2[:, None], H2[None, :]))
    np.fill_diagonal(pair, False)
    kap = 2.0 * cfg.diffusion.C * (D[:, None] + D[None, :]) / (rho[:, None] + rho[None, :])
    kmax = np.where(pair, kap, 0.0).max(axis=1)
    return 2.0 * ETA * h * h / (kmax * rho)


@pytest.mark.parametrize("pairs", ["all", "gather"])
def test_diffusion_dt_over_the_chosen_pairs(pairs):
    cfg, p, n = _run(pairs)
    want = _expected(cfg, p, n, pairs == "gather")
    assert np.allclose(p.dt[:n], want, rtol=1e-10, atol=0.0)


def test_gather_pairs_lift_the_limit_a_far_large_h_neighbour_sets():
    """In the clump, the 'all' step is set by halo particles of much larger h (scatter-only
    pairs); 'gather' drops them and is never smaller."""
    _, pa, n = _run("all")
    _, pg, _ = _run("gather")
    assert np.array_equal(pa.h[:n], pg.h[:n])          # the same state: only dt differs
    assert np.all(pg.dt[:n] >= pa.dt[:n] * (1 - 1e-12))
    assert np.max(pg.dt[:n] / pa.dt[:n]) > 3.0
