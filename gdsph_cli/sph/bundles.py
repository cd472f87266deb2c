"""Named inputs of the passes (design.md "Pass inputs"): a few bundles instead of ~60 positional
arguments, where a swapped pair of same-typed arrays passed silently.

Each bundle is a `collections.namedtuple` of arrays, flags and scalars, which Numba takes as
one argument in nopython mode (a heterogeneous tuple; `cache=True` keeps working, the classes
are module-level). A pass unpacks the fields it uses into locals before its prange loop, so
the loop body (and the machine code) is what it was with separate arguments.

A feature that is off passes its arrays empty (`EMPTY1`, `EMPTY3`) and its flag false: what is
off allocates nothing. Adding a term means adding a field to one bundle and filling it in its
builder below, not an argument to three signatures and their call sites. Room is left for
gravity (a bundle of its own, one more argument of the force pass) and for time-step rungs
(fields of `Step`, which already carries the active mask of every pass).

Which pass reads and writes which field is listed in `scheme.Scheme.passes`.
"""
from __future__ import annotations

from collections import namedtuple

import numpy as np

EMPTY1 = np.zeros(0)
EMPTY3 = np.zeros((0, 3))

# kernel, formulation and the core particle fields (local + ghosts). vel is the velocity of
# the force time (v_pred), vdr the drift velocity v^{n+1/2} (p.vel), u the predicted u.
Core = namedtuple("Core", (
    "kid", "sigma", "tsph", "do_fa",
    "pos", "vel", "vdr", "mass", "h", "rho", "P", "u", "fa",           # read
    "nngb", "divv", "vsig", "acc", "udot", "udot_id", "divv_dr"))     # written by some pass

# per-particle factors of the symmetric pair passes (forces.pressure_factors), and the fast
# signal speed v_f = sqrt(c_s^2 + B^2/rho) (Solver.signal_speeds)
Factors = namedtuple("Factors", ("F", "G", "IR", "X", "Xm", "iH", "gn", "vf"))

# which particles a pass updates, the time-step criteria and the particles' limits; block
# time-steps will add the rungs here
Step = namedtuple("Step", ("active", "courant", "eta_diff", "diff_dt_gather", "dt"))

# the h-rho iteration (sph/density.py): its constants and the rebuild flags it sets
HRho = namedtuple("HRho", ("self_fac", "eta", "tol", "maxit", "flag"))

# neighbour lists (neighbours.NeighbourData) and the per-thread scratch (pairs.Scratch)
Nb = namedtuple("Nb", ("pstart", "parts", "cstart", "cand", "rcand",
                       "scratch_f", "scratch_i", "scratch_m"))

# artificial viscosity (physics.md 8.1) and its Cullen-Dehnen switch (8.2). The gradient pass
# writes the switch's new values to *_new (neighbours still read last step's dvds_S).
Visc = namedtuple("Visc", (
    "on", "switch", "alpha0", "beta0", "alpha_max", "alpha_min", "decay_l", "time",
    "alpha", "dvds", "dvds_S", "t_dvds", "alpha_new", "dvds_new", "dvds_S_new"))

# thermal diffusion: turbulent (physics.md 8.4) and shock (8.3)
Diff = namedtuple("Diff", ("turb", "shock", "C", "D"))

# MHD (physics.md 5-6, 10): options, the field at the force time, and the MHD rates
Mhd = namedtuple("Mhd", (
    "on", "ec_ind", "tensile", "ar", "alpha_B", "B",
    "dBdt", "dBdt_id", "divB", "J", "divB_err", "a0", "acc_tens"))

# divergence cleaning (physics.md 7): psi, psi/c_h at the force time, c_h, and their rates
Clean = namedtuple("Clean", ("on", "sigma_c", "psi", "psi_ch", "ch", "dpsi", "dEclean"))


# ---------------------------------------------------------------------------
# builders: the one place that maps particle fields and scheme options to bundle fields
# ---------------------------------------------------------------------------
def arr(p, name, vec=False):
    """Particle field `name`, or an empty array when its feature is off."""
    if p.has(name):
        return p.arrays[name]
    return EMPTY3 if vec else EMPTY1


def core(sch, p):
    # u as the passes read it (conduction, the shock-normal estimate): with an EOS without u,
    # u is the compressional energy, not heat, so they read a uniform 1 (no conduction; the
    # normal along grad rho), as when u was not integrated (physics.md 5.7)
    u = np.ones(p.n_total) if sch.drops_heat else p.upred
    return Core(sch.kid, sch.sigma, sch.tsph, sch.fa,
                p.pos, p.vpred, p.vel, p.mass, p.h, p.rho, p.P, u, arr(p, "fa"),
                p.nngb, p.divv, p.vsig, p.acc, p.udot, p.udot_id, p.divv_dr)


def factors(p, vf, mhd_on):
    """Empty factor arrays for every particle (filled by forces.pressure_factors)."""
    nt = p.n_total
    F, G, IR, X, iH, gn = (np.empty(nt) for _ in range(6))
    Xm = np.empty(nt) if mhd_on else X
    return Factors(F, G, IR, X, Xm, iH, gn, vf)


def step(sch, p, active):
    return Step(active, sch.courant, sch.eta_diff, sch.diff_dt_gather, p.dt)


def hrho(sch, flag):
    return HRho(sch.self_fac, sch.eta, sch.h_tolerance, sch.h_max_iterations, flag)


def nb(nd, scratch):
    return Nb(nd.pstart, nd.parts, nd.cstart, nd.cand, nd.rcand,
              scratch.f, scratch.i, scratch.m)


def visc(sch, p, time=0.0, new=(EMPTY1, EMPTY1, EMPTY1)):
    return Visc(sch.av, sch.av_switch, sch.alpha0, sch.beta0, sch.alpha_max, sch.alpha_min,
                sch.decay_l, time, arr(p, "alpha"), arr(p, "dvds"), arr(p, "dvds_S"),
                arr(p, "t_dvds"), *new)


def diff(sch, p):
    return Diff(sch.turb, sch.shock, sch.C_turb, arr(p, "Dturb"))


def mhd(sch, p):
    return Mhd(sch.mhd, sch.ec_induction, sch.tensile, sch.resistivity, sch.alpha_B,
               p.Bpred if sch.mhd else EMPTY3,
               arr(p, "dBdt", True), arr(p, "dBdt_id", True), arr(p, "divB"), arr(p, "J"),
               arr(p, "divB_err"), arr(p, "a0", True), arr(p, "acc_tens", True))


def clean(sch, p, ch):
    return Clean(sch.cleaning, sch.sigma_c, arr(p, "psi"), arr(p, "psi_ch_pred"), ch,
                 arr(p, "dpsi_ch"), arr(p, "dEclean"))
