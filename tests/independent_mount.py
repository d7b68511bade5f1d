"""The second route of the ``mount`` hidden-effect tests, written with numpy and scipy alone.

It shares no code with the package (it imports nothing from rigtools but the record
writer): its own equations of motion, its own friction law, its own integration and
its own amplitude estimate.

Physics.  A payload of total mass ``m`` on springs and a damper over a shaken base;
per unit ``m``, with the top plate's share ``1 - rho`` and a second mass ``rho m`` on
its own spring and damper (the second mode; ``rho = 0`` without it), ``z = x1 - y``
and ``q = x2 - x1``::

    R(z, z') = wn^2 z + 2 zeta wn z' + k3 z^3 + mu z' / sqrt(z'^2 + v_s^2)
    S(q, q') = w2^2 q + 2 zeta2 w2 q'
    (1 - rho) x1'' = -R + rho S,   x2'' = -S,   y'' = A sin(w t)

The roll damper's dry friction is smoothed by the algebraic law ``v / sqrt(v^2 + v_s^2)``
over ``v_s = 0.3 mm/s`` (the package's virtual rig uses another law).  The top
accelerometer reads ``x1''``, the base one ``y''``.

Steady state.  Each base level is swept upward through the frequencies (the protocol
of the book's experiment, which keeps a stiffening mount on its upper branch): at each
frequency the periodic state found at the previous one is relaxed over a few periods
by ``scipy.integrate.solve_ivp`` and then polished by Newton's method on the period map
(shooting: the state after one period equals the state at its start), the Jacobian by
finite differences.  The levels are integrated together as one state.  Finally one
period is sampled, and the amplitude at the fundamental of each channel is the least-
squares fit of ``a sin(w t) + b cos(w t) + c``.

Measurement.  The level set differs from the shaker's by a few per cent; each channel's
amplitude has a relative and an additive error; runs whose reading reaches 95 % of
the accelerometers' +-4 g are left out, as an experimenter would.
"""
from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from rigtools.records import make_record

STANDARD_GRAVITY = 9.80665
#: Smoothing speed of the dry friction, m/s.
FRICTION_SPEED = 3e-4
#: Periods relaxed before the shooting, the most Newton steps, the largest step taken (relative to the
#: state's size), the tolerance and the relative step of the finite-difference Jacobian.
RELAX_PERIODS = 3
NEWTON_STEPS = 60
STEP_LIMIT = 0.3
NEWTON_TOL = 1e-5
SCALE_FLOOR = 1e-3
FD_STEP = 1e-4
#: The integration's relative tolerance, and its absolute one as a share of each coordinate's size.
RTOL = 1e-8
ATOL_SHARE = 1e-8
METHOD = "RK45"
#: Samples of the last period for the amplitude fit.
SAMPLES = 64


class Mount:
    """The mount's parameters per unit payload mass (SI)."""

    def __init__(self, fn_Hz, zeta, mu=0.0, k3=0.0, second_mode=None):
        self.wn = 2 * np.pi * fn_Hz
        self.zeta, self.mu, self.k3 = zeta, mu, k3
        if second_mode is None:
            self.rho, self.w2, self.zeta2 = 0.0, 1.0, 0.0
        else:
            f2, self.rho, self.zeta2 = second_mode
            self.w2 = 2 * np.pi * f2
        self.dim = 4 if self.rho else 2

    def forces(self, s):
        """``(R, S)`` of every level; ``s`` has shape (dim, levels)."""
        z, v = s[0], s[1]
        r = self.wn**2 * z + 2 * self.zeta * self.wn * v + self.k3 * z**3 \
            + self.mu * v / np.sqrt(v * v + FRICTION_SPEED**2)
        if not self.rho:
            return r, 0.0
        return r, self.w2**2 * s[2] + 2 * self.zeta2 * self.w2 * s[3]

    def top_acceleration(self, s):
        r, q = self.forces(s)
        return (-r + self.rho * q) / (1 - self.rho)

    def rhs(self, tau, flat, w, amp):
        """Derivative over the phase ``tau = w t`` of the runs' states (one column a run)."""
        st = flat.reshape(self.dim, -1)
        x1 = self.top_acceleration(st)
        out = [st[1], x1 - amp * np.sin(tau)]
        if self.rho:
            out += [st[3], -self.forces(st)[1] - x1]
        return (np.stack(out) / w).ravel()


def _period_map(mount, s0, w, amp, periods=1, t_eval=None):
    """The states after ``periods`` periods from ``s0`` (dim, runs), run ``i`` at ``w[i]``; and the
    states at the phases ``t_eval`` if given.  Time is the phase ``w t``, so that runs at different
    frequencies integrate together."""
    atol = ATOL_SHARE * np.maximum(np.abs(s0).max(axis=1, keepdims=True), 1e-9) * np.ones_like(s0)
    sol = solve_ivp(mount.rhs, (0.0, periods * 2 * np.pi), s0.ravel(), method=METHOD, rtol=RTOL,
                    atol=atol.ravel(), args=(w, amp), t_eval=t_eval)
    if not sol.success:
        raise RuntimeError(f"independent_mount: integration failed: {sol.message}")
    end = sol.y[:, -1].reshape(mount.dim, -1)
    return end, (sol.y.reshape(mount.dim, -1, sol.t.size) if t_eval is not None else None)


def _linear_start(mount, w, amp):
    """The steady state of the viscous mount without friction, cubic term or second mode (phase 0)."""
    zc = -amp / (mount.wn**2 - w * w + 2j * mount.zeta * mount.wn * w)   # z = Im(zc exp(j w t))
    s = np.zeros((mount.dim, amp.size))
    s[0], s[1] = zc.imag, (1j * w * zc).imag
    return s


def periodic_state(mount, w, amp, guess):
    """The periodic states of the runs (frequencies ``w``, levels ``amp``) near ``guess``: relaxed
    over a few periods, then Newton on the period map.

    The Newton step's Jacobian comes from the same integration: the states and their ``dim``
    perturbed copies are integrated together.
    """
    n, d = amp.size, mount.dim
    s, _ = _period_map(mount, guess, w, amp, periods=RELAX_PERIODS)
    ww, aa = np.tile(w, d + 1), np.tile(amp, d + 1)
    for _ in range(NEWTON_STEPS):
        size = np.abs(s).max(axis=1, keepdims=True) + 1e-12
        # each run judged by its own amplitude (a velocity crossing zero by its displacement's)
        amplitude = np.hypot(s[0::2], s[1::2] / w).repeat(2, axis=0)
        amplitude[1::2] *= w
        scale = np.maximum(amplitude, SCALE_FLOOR * size)
        h = FD_STEP * size[:, 0]
        stack = np.concatenate([s] + [s + h[j] * np.eye(d)[:, j:j + 1] for j in range(d)], axis=1)
        end, _ = _period_map(mount, stack, ww, aa)
        r = end[:, :n] - s
        if np.all(np.abs(r) <= NEWTON_TOL * scale):
            break
        jac = np.empty((n, d, d))
        for j in range(d):
            jac[:, :, j] = (end[:, (j + 1) * n:(j + 2) * n] - end[:, :n]).T / h[j]
        jac -= np.eye(d)[None]
        step = np.linalg.solve(jac, -r.T[:, :, None])[:, :, 0].T
        # a run whose Newton step is large is still far from its orbit (a jump down from the upper
        # branch, say): it relaxes by the period just integrated instead
        ok = np.all(np.abs(step) <= STEP_LIMIT * scale, axis=0)
        s = np.where(ok, s + step, end[:, :n])
    else:
        raise RuntimeError("independent_mount: no periodic state found")
    return s


def fundamental_amplitude(t, signal, w):
    """Amplitude of ``a sin(w t) + b cos(w t) + c`` fitted to ``signal`` by least squares."""
    phi = np.column_stack([np.sin(w * t), np.cos(w * t), np.ones_like(t)])
    coef, *_ = np.linalg.lstsq(phi, signal, rcond=None)
    return float(np.hypot(coef[0], coef[1]))


def steady_amplitudes(fn_Hz, zeta, f_Hz, base_m_per_s2, mu=0.0, k3=0.0, second_mode=None):
    """Base and top amplitudes at the fundamental of the steady state of every run.

    ``f_Hz`` (k,) ascending; ``base_m_per_s2`` (k, levels), the base amplitude of every run.
    A stiffening mount is swept upward level by level, each frequency starting from the
    state found at the one below (its upper branch); the other mounts have one steady
    state, searched for every run at once from the viscous mount's.  Returns two arrays
    (k, levels).
    """
    mount = Mount(fn_Hz, zeta, mu, k3, second_mode)
    amp = np.asarray(base_m_per_s2, float)
    w = np.repeat(2 * np.pi * np.asarray(f_Hz, float)[:, None], amp.shape[1], axis=1)
    if k3:
        states, s = [], None
        for wk, ak in zip(w, amp):
            s = periodic_state(mount, wk, ak, _linear_start(mount, wk, ak) if s is None else s)
            states.append(s)
        s = np.concatenate(states, axis=1)
    else:
        s = periodic_state(mount, w.ravel(), amp.ravel(), _linear_start(mount, w.ravel(), amp.ravel()))
    tau = np.arange(SAMPLES) * 2 * np.pi / SAMPLES
    _, states = _period_map(mount, s, w.ravel(), amp.ravel(), t_eval=tau)
    top = np.array([fundamental_amplitude(tau, mount.top_acceleration(states[:, i, :]), 1)
                    for i in range(w.size)])
    base = np.array([fundamental_amplitude(tau, a * np.sin(tau), 1) for a in amp.ravel()])
    return base.reshape(amp.shape), top.reshape(amp.shape)


def record(seed, fn_Hz, zeta, f_Hz, levels, mu=0.0, k3=0.0, second_mode=None, relative_noise=0.005,
           additive_noise=3e-4, level_scatter=0.03, title="planted case, independent steady-state route"):
    """A ``mount`` record of a stepped-sine test by this route, with seeded measurement errors."""
    rng = np.random.default_rng(seed)
    f = np.sort(np.asarray(f_Hz, float))
    lev = np.asarray(levels, float)
    base = lev[None, :] * (1 + level_scatter * rng.standard_normal((f.size, lev.size)))
    b, t = steady_amplitudes(fn_Hz, zeta, f, base, mu, k3, second_mode)
    ff = np.repeat(f[:, None], lev.size, axis=1)
    b_read = np.abs(b * (1 + relative_noise * rng.standard_normal(b.shape)) + additive_noise * rng.standard_normal(b.shape))
    t_read = np.abs(t * (1 + relative_noise * rng.standard_normal(t.shape)) + additive_noise * rng.standard_normal(t.shape))
    keep = np.maximum(b_read, t_read) < 0.95 * 4 * STANDARD_GRAVITY  # the accelerometers' range
    order = np.lexsort((ff[keep], np.broadcast_to(lev, ff.shape)[keep]))
    return make_record("mount", {"f [Hz]": ff[keep][order], "base [m/s^2]": np.round(b_read[keep][order], 5),
                                 "top [m/s^2]": np.round(t_read[keep][order], 5)}, title=title)
