"""time.eta_u (physics.md 9.2): where du/dt < 0 a particle's step is at most eta_u u / |du/dt|,
so one step cannot take u below 0; off by default (the paper's code has no such limit)."""
import numpy as np

from gdsph_cli import config as config_mod
from gdsph_cli.scheme import Scheme
from gdsph_cli.solver import Solver


def _state(eta_u):
    rng = np.random.default_rng(7)
    n = 800
    pos = 5.0 + rng.random((n, 3))
    cfg = config_mod.config_from_dict(
        {"ic": {"file": "unused.h5"}, "sph": {"kernel": "cubic", "neighbours": 58},
         "time": {"eta_u": eta_u}}, "<eta_u>", check_files=False)
    sch = Scheme.from_config(cfg)
    p = sch.new_particles(n)
    p.pos[:] = pos
    p.vel[:] = p.vpred[:] = 2.0 * rng.normal(size=(n, 3))     # supersonic: strong p dV cooling
    p.mass[:] = 1.0 / n
    p.h[:] = 0.1
    p.u[:] = p.upred[:] = 0.05 + rng.random(n)
    Solver(cfg, p, np.full(3, 10.0), np.zeros(3, dtype=bool), scheme=sch).compute_rates(0.0, sort=False)
    return p, n


def test_eta_u_bounds_the_fall_of_u_in_a_step():
    eta = 0.05
    free, n = _state(None)
    lim, _ = _state(eta)
    # the fall of u over a step: the ideal p dV rate moves it over the drift, the heat of AV
    # comes in the kicks, so the lower of the two rates (physics.md 9.1-9.2)
    fall = np.minimum(free.udot[:n], free.udot_id[:n])
    cool = fall < 0.0
    bound = np.full(n, np.inf)
    bound[cool] = eta * free.upred[:n][cool] / -fall[cool]
    # without the limit some particle's step would take more than eta of its u ...
    assert np.any(free.dt[:n] > bound * (1 + 1e-9))
    # ... with it every step is the smaller of the other criteria and this bound, exactly
    assert np.allclose(lim.dt[:n], np.minimum(free.dt[:n], bound), rtol=1e-12, atol=0.0)
