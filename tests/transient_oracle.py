"""Test oracle: direct time integration of ``M q'' + (C + Omega(t) G1) q' + K q = f(t) v``.

Not part of the package: it exists to check the quasi-static synthesis of variable-speed signals
``x(t) = Re sum_k H_k(rho_k w(t)) F_k(t) exp(i rho_k phi(t))`` against the equations of motion.

Method (exact up to two controlled approximations, both quantified below: the gyroscopic matrix
frozen per block, and the forcing interpolated within a sample step).

* State. The first-order modal state of :mod:`cbmsynth.solve.response` with the physical gyroscopic
  term: ``z = [W_f eta_f ; eta']``, ``z' = A(Omega) z + b f(t)``,
  ``A(Omega) = [[0, W_f P_f], [-[W_f; 0], -(C_m + Omega G_m)]]``, ``b = [0; Phi^T v]``: real, of the
  order of the highest natural frequency in norm.
* Blocks. ``A`` is frozen per block of ``block_s`` seconds at the block's mean speed ``Omega_b``
  (exactly ``(phi_end - phi_start) / duration``) and diagonalised there, ``A_b = V Lambda V^-1``; the
  physical state ``z`` is carried across block boundaries (re-projected on the next block's modes).
  Inside a block the speed deviation ``delta = Omega - Omega_b`` enters to first order
  (``gyro_correction``, see :func:`_gyro_first_order`): ``A = A_b - delta G`` exactly, so the response
  ``z1`` to the force ``-delta G z0`` of the frozen solution ``z0`` is integrated alongside; what is
  left is ``O(delta^2)``, second order in ``block_s``. oh58c run-up 5400 -> 6060 rpm in 1 s: blocks
  of 0.1 / 0.05 / 0.025 s differ from 0.0125 s by 2.8e-7 / 7.7e-8 / 2.4e-8 of the rms (without the
  correction the freeze is first order: 0.01 s vs 0.005 s already 4.6e-5). A spinning disk whose speed
  doubles in 0.1 s (test): 2.4e-5 against DOP853 with 5 ms blocks.
* Steps. Within a block each complex modal coordinate ``xi_j' = lambda_j xi_j + r_j f(t)`` is stepped
  exactly over a sample (``xi_{n+1} = exp(lambda h) xi_n + r int exp(lambda (h - tau)) f dtau``), the
  integral taken in closed form (phi-functions) for a forcing that is a quintic Hermite interpolant of
  ``f, f', f''`` on ``m`` substeps of the sample step: interpolation error
  ``(w H)^6 / 46080`` relative (``w``: highest line, ``H = h / m``), ``m`` chosen so that
  ``w H <= 0.2`` (<= 1.4e-9). The kernel ``exp(lambda (h - tau))`` is integrated exactly, so stiff modes
  (``|lambda h|`` up to ~1e4 for the 21 MHz ring modes) need no small step. ``f`` and its derivatives
  come analytically from the lines, with the phase a cubic Hermite interpolant of the sampled
  ``(phi, Omega)`` (error ``Omega''' h^4 / 384``, ~1e-20 rad here) and the amplitudes linear between
  samples. The phase is therefore exact to round-off inside a step (no locally-harmonic assumption:
  that one would err by ``0.5 rho Omega' tau^2``, ~5e-6 rad for order 95 at 69 rad/s^2 over one step).
* Output. Acceleration at the rows ``C_v (A z + b f)`` at every sample, ``C_v = rows Phi [0 I]``.
* Initial state. The steady state of the system frozen at ``Omega(t_0)``, or (``initial="first_order"``,
  the default) that plus the first slowly-varying correction, which removes most of the start-up
  transient when the speed is already changing at ``t_0`` (the 11.7 Hz mode of oh58c would ring for
  ~1 s otherwise).

Conjugate symmetry: ``A`` is real, so only the eigenvalues with ``Im >= 0`` are integrated
(``z = Re sum_j c_j V_j xi_j``, ``c_j = 2`` for complex pairs, 1 for real eigenvalues).

Measured on oh58c (mesh orders 19 k, k = 1..5, Table 2 normal load at 350.1 N m, 1 s at 25.6 kHz;
rms of the difference over the rms of the oracle, channels A_input_lateral / B_bearing_lateral /
C_bearing_lateral):

=====================================  ==========================  ==========================
                                       run-up 5400 -> 6060 rpm/1s  jitter +-0.5 % at 2 Hz
=====================================  ==========================  ==========================
quasi-static (:func:`quasi_static`)    0.62 % / 1.68 % / 1.59 %    0.40 % / 0.35 % / 0.30 %
+ first-order order-frame correction   0.013 % / 0.12 % / 0.094 %  0.008 % / 0.009 % / 0.013 %
physical first order (slowly_varying)  0.014 % / 0.12 % / 0.092 %  0.007 % / 0.009 % / 0.013 %
=====================================  ==========================  ==========================

The run-up's worst part is the first mesh harmonic crossing the 1722 Hz mode near 5440 rpm
(t ~ 0.06 s): there ``|w'| / Re(lambda)^2 = 2.8 %`` (:func:`cbmsynth.solve.response.quasi_static_error`)
and the 20 ms windowed error reaches 2.5-2.7 % on B and C.
"""

from __future__ import annotations

from math import factorial

import numpy as np
import scipy.linalg as sla

from cbmsynth.solve.response import ModalBasis, OrderResponse, modal_basis

_WH_MAX = 0.2  # highest line frequency x substep: quintic Hermite error (wH)^6 / 46080 <= 1.4e-9


# ---------------------------------------------------------------------------------------- numerics
def phi_functions(z, kmax: int) -> np.ndarray:
    """``phi_k(z) = int_0^1 exp((1 - t) z) t^(k-1) / (k-1)! dt`` for ``k = 0..kmax`` (``phi_0 = e^z``).

    Taylor series for ``|z| < 1`` (the recurrence ``phi_{k+1} = (phi_k - 1/k!) / z`` cancels there),
    the recurrence elsewhere. Returns shape ``(kmax + 1,) + z.shape``.
    """
    z = np.asarray(z, complex)
    out = np.empty((kmax + 1,) + z.shape, complex)
    out[0] = np.exp(z)
    small = np.abs(z) < 1.0
    zs = np.where(small, z, 0.0)
    zl = np.where(small, 1.0, z)
    for k in range(1, kmax + 1):
        # series: phi_k(z) = sum_i z^i / (i + k)!, 30 terms: 1 / 30! << eps
        series = np.zeros(z.shape, complex)
        for i in range(29, -1, -1):
            series = series * zs / (i + k + 1) + 1.0
        series /= factorial(k)
        recur = (out[k - 1] - 1.0 / factorial(k - 1)) / zl
        out[k] = np.where(small, series, recur)
    return out


def _hermite5_monomials() -> np.ndarray:
    """T (6, 6): monomial coefficients ``a = T d`` of the quintic on [0, 1] with
    ``d = (p(0), p'(0), p''(0), p(1), p'(1), p''(1))``."""
    rows = []
    for x in (0.0, 1.0):
        for der in range(3):
            rows.append(
                [
                    factorial(k) / factorial(k - der) * x ** (k - der) if k >= der else 0.0
                    for k in range(6)
                ]
            )
    return np.linalg.inv(np.array(rows))


_T5 = _hermite5_monomials()


def _step_weights(lam: np.ndarray, h: float, m: int) -> tuple[np.ndarray, np.ndarray]:
    """Per mode: ``exp(lambda h)`` and the weights (3 (m + 1), N) that map the node data
    ``(f, H f', H^2 f'')`` at the ``m + 1`` substep nodes of a sample step to
    ``int_0^h exp(lambda (h - tau)) f(tau) dtau`` (``H = h / m``)."""
    big_h = h / m
    z = lam * big_h
    ph = phi_functions(z, 6)  # (7, N)
    # int_0^1 exp(z (1 - x)) x^k dx = k! phi_{k+1}(z)
    mono = np.stack([factorial(k) * ph[k + 1] for k in range(6)])  # (6, N)
    w = big_h * (_T5.T @ mono)  # (6, N): left (f, Hf', H^2 f''), right (...)
    decay = np.exp(np.outer(np.arange(m - 1, -1, -1), z))  # (m, N): exp(lambda (m-1-s) H)
    nodes = np.zeros((m + 1, 3, lam.size), complex)
    nodes[:m] += decay[:, None, :] * w[None, :3]
    nodes[1:] += decay[:, None, :] * w[None, 3:]
    return np.exp(lam * h), nodes.reshape(3 * (m + 1), lam.size)


# ------------------------------------------------------------------------------------------ system
class _Frozen:
    """The diagonalised state equation at one speed, upper-half modes only."""

    def __init__(self, a: np.ndarray, b_state: np.ndarray, cv: np.ndarray):
        lam, vec = sla.eig(a, overwrite_a=True, check_finite=False)
        vinv = sla.inv(vec, check_finite=False)
        keep = lam.imag >= 0
        self.lam = lam[keep]
        self.weight = np.where(self.lam.imag > 0, 2.0, 1.0)
        self.vec = vec[:, keep]
        self.vinv = vinv[keep]
        self.r = self.vinv @ b_state
        self.out = (cv @ self.vec) * (self.weight * self.lam)  # (n_out, N): acceleration from xi

    def project(self, z: np.ndarray) -> np.ndarray:
        return self.vinv @ z

    def state(self, xi: np.ndarray) -> np.ndarray:
        return (self.vec @ (self.weight * xi)).real


def state_matrix(basis: ModalBasis, omega: float) -> np.ndarray:
    """``A(Omega)`` (n_state, n_state), 1/s: the physical state matrix at input speed ``omega``."""
    a = basis.stiffness_block()
    nf = basis.n_flex
    a[nf:, nf:] = -(basis.damping + omega * basis.gyroscopic)
    return a


def _gyro_block(basis: ModalBasis) -> np.ndarray:
    """``-dA/dOmega``: the gyroscopic part of the state matrix per rad/s."""
    g = np.zeros((basis.n_state, basis.n_state))
    g[basis.n_flex :, basis.n_flex :] = basis.gyroscopic
    return g


def _line_data(t, omega, phi, orders, amps, m):
    """Forcing ``(f, H f', H^2 f'')`` at the ``m + 1`` substep nodes of every sample interval,
    shape (n - 1, m + 1, 3); interval-local derivatives (the amplitude is linear per interval)."""
    h = t[1] - t[0]
    x = np.arange(m + 1) / m  # (m+1,)
    # cubic Hermite of phi through (phi_n, omega_n), (phi_{n+1}, omega_{n+1})
    # (the h00 basis enters through h00 + h01 = 1: phi = phi_n + h01 (phi_{n+1} - phi_n) + ...)
    h10, h01, h11 = x**3 - 2 * x**2 + x, -2 * x**3 + 3 * x**2, x**3 - x**2
    d10, d01, d11 = 3 * x**2 - 4 * x + 1, -6 * x**2 + 6 * x, 3 * x**2 - 2 * x
    s10, s01, s11 = 6 * x - 4, -12 * x + 6, 6 * x - 2
    p0 = phi[:-1, None]
    w0, w1 = h * omega[:-1, None], h * omega[1:, None]
    dphi = phi[1:, None] - p0
    ph = p0 + (h10 * w0 + h01 * dphi + h11 * w1)
    om = (d10 * w0 + d01 * dphi + d11 * w1) / h
    om_dot = (s10 * w0 + s01 * dphi + s11 * w1) / h**2
    big_h = h / m
    f = np.zeros(ph.shape + (3,))
    for rho, c in zip(orders, amps, strict=True):
        c = np.broadcast_to(np.asarray(c, complex), t.shape)
        c0, c1 = c[:-1, None], c[1:, None]
        cdot = (c1 - c0) / h
        cx = c0 + x * (c1 - c0)
        e = np.exp(1j * rho * ph)
        f[..., 0] += (cx * e).real
        f[..., 1] += big_h * ((cdot + 1j * rho * om * cx) * e).real
        f[..., 2] += (
            big_h**2
            * ((2j * rho * om * cdot + (1j * rho * om_dot - (rho * om) ** 2) * cx) * e).real
        )
    return f


def _forcing(t, omega, phi, orders, amps):
    """``f(t_n) = Re sum_k c_k exp(i rho_k phi_n)`` and its time derivative, shape (2, n)."""
    f = np.zeros((2,) + t.shape)
    for rho, c in zip(orders, amps, strict=True):
        c = np.broadcast_to(np.asarray(c, complex), t.shape)
        g = c * np.exp(1j * rho * phi)
        f[0] += g.real
        f[1] += (np.gradient(c, t) * np.exp(1j * rho * phi) + 1j * rho * omega * g).real
    return f


def _initial_state(basis, b_state, omega, omega_dot, phi0, orders, amps0, amps_dot0, first_order):
    """Steady state of the system frozen at ``omega``, plus (``first_order``) the slowly-varying
    correction ``Z1 = -R dZ0/dt``: ``Z0 = R b c``, ``R = (i w - A)^-1``,
    ``dZ0/dt = -R (i w' + Omega' G) R b c + R b c'`` (``A' = -Omega' G``)."""
    a = state_matrix(basis, omega)
    g = _gyro_block(basis)
    z = np.zeros(basis.n_state)
    for rho, c, cdot in zip(orders, amps0, amps_dot0, strict=True):
        lu = sla.lu_factor(1j * rho * omega * np.eye(a.shape[0]) - a)
        z0 = sla.lu_solve(lu, b_state * c)
        if first_order:
            dz0 = -sla.lu_solve(lu, (1j * rho * omega_dot) * z0 + omega_dot * (g @ z0))
            dz0 += sla.lu_solve(lu, b_state * cdot)
            z0 = z0 - sla.lu_solve(lu, dz0)
        z += (z0 * np.exp(1j * rho * phi0)).real
    return z


def _check_profile(t, omega, phi):
    t, omega, phi = (np.asarray(x, float) for x in (t, omega, phi))
    if t.ndim != 1 or t.size < 2 or omega.shape != t.shape or phi.shape != t.shape:
        raise ValueError("t, omega and phi must be 1-d arrays of one length >= 2")
    h = t[1] - t[0]
    if h <= 0 or np.abs(np.diff(t) - h).max() > 1e-9 * h:
        raise ValueError("t must be uniformly spaced and increasing")
    return t, omega, phi, h


def _amplitudes(amplitudes, n_lines, n):
    amps = np.asarray(amplitudes, complex)
    if amps.shape == (n_lines,):
        amps = np.repeat(amps[:, None], n, axis=1)
    if amps.shape != (n_lines, n):
        raise ValueError(f"amplitudes must have shape ({n_lines},) or ({n_lines}, {n})")
    return amps


# ------------------------------------------------------------------------------------------- API
def integrate(
    model,
    damping,
    load_vector,
    rows,
    t,
    omega,
    phi,
    orders,
    amplitudes,
    *,
    block_s: float = 0.05,
    substeps: int | None = None,
    initial: str = "first_order",
    gyro_correction: bool = True,
    basis: ModalBasis | None = None,
) -> np.ndarray:
    """Acceleration at ``rows`` of ``M q'' + (C + Omega(t) G1) q' + K q = f(t) v`` by direct
    integration, ``f(t) = Re sum_k c_k(t) exp(i rho_k phi(t))``.

    Parameters
    ----------
    model : Model (or any object with M, C, K, G1)
    damping : ndarray (n_dof, n_dof) or None
        Damping matrix, N s/m (None: ``model.C``); ignored when ``basis`` is given.
    load_vector : ndarray, shape (n_dof,)
        ``v``: generalised load per newton.
    rows : ndarray, shape (n_out, n_dof)
        Output rows; the result is ``rows @ q''``.
    t : ndarray, shape (n,)
        Uniform sample times, s.
    omega, phi : ndarray, shape (n,)
        Input speed (rad/s) and angle (rad) at ``t``, consistent (``phi' = omega``).
    orders : sequence of float, length n_lines
        ``rho_k``: line frequency per unit input speed.
    amplitudes : array_like of complex, shape (n_lines,) or (n_lines, n)
        ``c_k`` (N), constant or sampled (linear between samples).
    block_s : float
        Duration over which the gyroscopic matrix is frozen (at the block's mean speed), s.
    substeps : int, optional
        Quintic Hermite substeps per sample step (default: highest line frequency x substep <= 0.2).
    initial : {"first_order", "steady", "rest"}
        Initial state: the frozen steady state at ``t[0]``, with or without the first slowly-varying
        correction, or rest (``q = q' = 0``).
    gyro_correction : bool
        Add the first-order response to the speed's deviation from the block mean inside each
        block (the freeze error becomes second order in that deviation).
    basis : ModalBasis, optional

    Returns
    -------
    ndarray, shape (n_out, n)
        Acceleration, m/s^2.
    """
    t, omega, phi, h = _check_profile(t, omega, phi)
    orders = np.asarray(orders, float).ravel()
    amps = _amplitudes(amplitudes, orders.size, t.size)
    b = modal_basis(model, damping) if basis is None else basis
    rows = np.atleast_2d(np.asarray(rows, float))
    b_state = b.load_state(load_vector)
    cv = b.velocity_rows(rows)
    if substeps is None:
        w_max = np.abs(orders).max() * np.abs(omega).max()
        substeps = max(1, int(np.ceil(w_max * h / _WH_MAX)))
    m = int(substeps)
    if initial not in ("first_order", "steady", "rest"):
        raise ValueError("initial must be 'first_order', 'steady' or 'rest'")
    if initial == "rest":
        z = np.zeros(b.n_state)
    else:
        z = _initial_state(
            b,
            b_state,
            omega[0],
            (omega[1] - omega[0]) / h,
            phi[0],
            orders,
            amps[:, 0],
            (amps[:, 1] - amps[:, 0]) / h,
            initial == "first_order",
        )

    n = t.size
    per_block = max(1, int(round(block_s / h)))
    acc = np.empty((rows.shape[0], n))
    f_samples = _forcing(t, omega, phi, orders, amps)
    rates = (
        (np.gradient(omega, h), np.gradient(np.gradient(omega, h), h)) if gyro_correction else None
    )
    start = 0
    while start < n - 1:
        stop = min(start + per_block, n - 1)  # intervals start..stop-1, samples start..stop
        blk = slice(start, stop + 1)
        mean_speed = (phi[stop] - phi[start]) / (t[stop] - t[start])
        sys = _Frozen(state_matrix(b, mean_speed), b_state, cv)
        decay, weights = _step_weights(sys.lam, h, m)
        data = _line_data(t[blk], omega[blk], phi[blk], orders, amps[:, blk], m)
        xis = _recurrence(decay, sys.project(z), (data.reshape(stop - start, -1) @ weights) * sys.r)
        block_acc = (xis @ sys.out.T).real.T
        z = sys.state(xis[-1])
        if gyro_correction:
            d_acc, d_z = _gyro_first_order(
                b,
                sys,
                mean_speed,
                b_state,
                cv,
                h,
                xis,
                f_samples[:, blk],
                omega[blk] - mean_speed,
                rates[0][blk],
                rates[1][blk],
            )
            block_acc += d_acc
            z += d_z
        # samples start..stop-1 from this block (stop is the next block's first)
        last = stop + 1 if stop == n - 1 else stop
        acc[:, start:last] = block_acc[:, : last - start]
        start = stop
    # direct feedthrough of the force into the acceleration: rows M^-1 v f
    acc += (cv @ b_state)[:, None] * f_samples[0][None, :]
    return acc


def _recurrence(decay, xi0, drive):
    """``xi_{k+1} = decay xi_k + drive_k`` from ``xi0``: shape (n_int + 1, N)."""
    xis = np.empty((drive.shape[0] + 1, xi0.size), complex)
    xis[0] = xi = xi0
    for k in range(drive.shape[0]):
        xi = decay * xi + drive[k]
        xis[k + 1] = xi
    return xis


def _gyro_first_order(b, sys, speed, b_state, cv, h, xis, f, delta, delta_dot, delta_ddot):
    """First-order correction for the speed deviation ``delta(t) = Omega(t) - Omega_b`` within a
    block. With ``A(Omega) = A_b - delta G``: ``z = z0 + z1 + O(delta^2)``, ``z0`` the frozen
    solution, ``z1' = A_b z1 + p``, ``p = -delta G z0``, ``z1 = 0`` at the block start. ``p`` and its
    two derivatives are exact at the samples (``z0' = A_b z0 + b f``, ``z0'' = A_b z0' + b f'``), so
    ``z1`` is stepped like ``xi`` with a quintic Hermite ``p`` over whole sample steps (error
    ``(w h)^6 / 46080 <= 4e-3`` of a term that is itself ~1e-3). Returns the acceleration
    (n_out, n_samples) and the end state (n_state,) of ``z1``. ``G`` acts on the velocity block only,
    so only the modal velocities ``u`` and their derivatives are formed."""
    nf = b.n_flex
    flex = np.flatnonzero(b.flexible)
    wf = b.omega[flex]
    x = xis * sys.weight
    vec = sys.vec
    z0 = x.real @ vec.real.T - x.imag @ vec.imag.T  # Re(V c xi): (n_s, n_state)
    zd, u = z0[:, :nf], z0[:, nf:]
    dmat_t = (b.damping + speed * b.gyroscopic).T
    load = b_state[nf:]

    def rate(zd, u, f):  # z' = A_b z + b f, by blocks
        u1 = f[:, None] * load - u @ dmat_t
        u1[:, flex] -= zd * wf
        return u[:, flex] * wf, u1

    zd1, u1 = rate(zd, u, f[0])
    _, u2 = rate(zd1, u1, f[1])
    # (G u) projected on the upper modes: u @ G^T @ V^-1[:, velocity]^T
    k = b.gyroscopic.T @ sys.vinv[:, nf:].T  # (n, N) complex
    kr, ki = k.real.copy(), k.imag.copy()
    g0, g1, g2 = (y @ kr + 1j * (y @ ki) for y in (u, u1, u2))
    d0, d1, d2 = delta[:, None], delta_dot[:, None], delta_ddot[:, None]
    q = np.stack(
        [-d0 * g0, -h * (d1 * g0 + d0 * g1), -(h**2) * (d2 * g0 + 2 * d1 * g1 + d0 * g2)], axis=1
    )  # (n_s, 3, N): p, h p', h^2 p'' projected
    decay, w = _step_weights(sys.lam, h, 1)  # (6, N): left node, right node
    drive = (q[:-1] * w[None, :3]).sum(axis=1) + (q[1:] * w[None, 3:]).sum(axis=1)
    xi1 = _recurrence(decay, np.zeros(sys.lam.size, complex), drive)
    # z1' = A_b z1 + p: the p term reaches the rows directly
    direct = -delta * (u @ (cv[:, nf:] @ b.gyroscopic).T).T
    return (xi1 @ sys.out.T).real.T + direct, sys.state(xi1[-1])


def quasi_static(responses, t, omega, phi, amplitudes, *, first_order: bool = False) -> np.ndarray:
    """The quasi-static synthesis ``Re sum_k a_k(rho_k Omega(t)) c_k(t) exp(i rho_k phi(t))``,
    with the order responses evaluated at every sample (exact steady state at the instantaneous
    line frequency).

    Parameters
    ----------
    responses : sequence of OrderResponse, one per line
    t, omega, phi : ndarray, shape (n,)
    amplitudes : array_like of complex, shape (n_lines,) or (n_lines, n)
    first_order : bool
        Add the first slowly-varying correction of each order-response term,
        ``L R [i w / (i w - lambda) + i w' lambda / (i w - lambda)^3 - lambda c' / (c (i w - lambda)^2)]``.
        It is exact for the order's own (complex, time-invariant) system; the physical system differs
        by the term ``d/dt (Omega G1 q)`` (the order system has ``G = (w / rho) G1`` tied to the line
        frequency, and its slowly-varying expansion lets that factor vary with ``w``).

    Returns
    -------
    ndarray, shape (n_out, n)
    """
    t, omega, phi, h = _check_profile(t, omega, phi)
    amps = _amplitudes(amplitudes, len(responses), t.size)
    out = None
    omega_dot = np.gradient(omega, h)
    for resp, c in zip(responses, amps, strict=True):
        rho: float = resp.order
        w = rho * omega
        if not first_order:
            a = resp.acceleration(w / (2 * np.pi)) * c[:, None]
        else:
            cdot = np.gradient(c, h)
            s = 1j * w[:, None]
            d = s - resp.poles
            lam = resp.poles
            kern = s / d + (1j * rho * omega_dot[:, None]) * lam / d**3
            kern_c = -lam / d**2
            a = (kern * c[:, None]) @ resp.residues.T + (kern_c * cdot[:, None]) @ resp.residues.T
            a += resp.direct * (s * c[:, None] + cdot[:, None])
        x = (a * np.exp(1j * rho * phi)[:, None]).real.T
        out = x if out is None else out + x
    return out


def slowly_varying(
    model,
    damping,
    load_vector,
    rows,
    t,
    omega,
    phi,
    orders,
    amplitudes,
    *,
    speed_step: float = 0.25,
    basis: ModalBasis | None = None,
) -> np.ndarray:
    """The physical system's slowly-varying synthesis to first order (a reference for corrections).

    ``z = Re sum_k (Z0_k + Z1_k) exp(i rho_k phi)``, ``Z0 = R b c``, ``R = (i w - A(Omega))^-1``,
    ``Z1 = -R dZ0/dt = Omega' R^2 (i rho + G) Z0 - R^2 b c'`` (``A' = -Omega' G``), read as the
    acceleration ``C_v (A z + b f)``. Unlike ``quasi_static(first_order=True)`` it keeps the physical
    ``Omega G1`` (not the order system's ``(w / rho) G1``). The three coefficient functions of
    ``Omega`` (of ``c``, ``Omega' c`` and ``c'``) are solved densely on a grid of ``speed_step``
    rad/s and interpolated by cubic splines (a resonance spans ~10 rad/s of input speed for oh58c).

    Returns
    -------
    ndarray, shape (n_out, n)
    """
    from scipy.interpolate import CubicSpline

    t, omega, phi, h = _check_profile(t, omega, phi)
    orders = np.asarray(orders, float).ravel()
    amps = _amplitudes(amplitudes, orders.size, t.size)
    b = modal_basis(model, damping) if basis is None else basis
    b_state = b.load_state(load_vector)
    cv = b.velocity_rows(np.atleast_2d(np.asarray(rows, float)))
    g = _gyro_block(b)
    lo, hi = omega.min(), omega.max()
    n_grid = max(4, int(np.ceil((hi - lo) / speed_step)) + 1)
    grid = np.linspace(lo - speed_step, hi + speed_step, n_grid + 2)
    eye = np.eye(b.n_state)
    omega_dot = np.gradient(omega, h)
    out = np.zeros((cv.shape[0], t.size))
    for rho, c in zip(orders, amps, strict=True):
        coef = np.empty((grid.size, 3, cv.shape[0]), complex)
        for i, om in enumerate(grid):
            a = state_matrix(b, om)
            lu = sla.lu_factor(1j * rho * om * eye - a)
            z0 = sla.lu_solve(lu, b_state.astype(complex))
            y_om = sla.lu_solve(lu, sla.lu_solve(lu, 1j * rho * z0 + g @ z0))
            y_c = -sla.lu_solve(lu, sla.lu_solve(lu, b_state.astype(complex)))
            coef[i, 0] = cv @ (a @ z0 + b_state)
            coef[i, 1] = cv @ (a @ y_om)
            coef[i, 2] = cv @ (a @ y_c)
        spline = CubicSpline(grid, coef, axis=0)(omega)  # (n, 3, n_out)
        cdot = np.gradient(c, h)
        amp = spline[:, 0] * c[:, None] + spline[:, 1] * (omega_dot * c)[:, None]
        amp += spline[:, 2] * cdot[:, None]
        out += (amp * np.exp(1j * rho * phi)[:, None]).real.T
    return out


def order_responses(model, damping, load_vector, rows, orders, basis=None) -> list[OrderResponse]:
    """:func:`cbmsynth.solve.response.order_response` for each order, sharing one basis."""
    from cbmsynth.solve.response import order_response

    b = modal_basis(model, damping) if basis is None else basis
    return [order_response(model, None, o, load_vector, rows, basis=b) for o in orders]


def run_up(t, speed0_rpm, speed1_rpm, duration_s):
    """Linear run-up: ``omega`` (rad/s) and ``phi`` (rad, 0 at t = 0) at ``t``."""
    w0 = 2 * np.pi * speed0_rpm / 60
    rate = 2 * np.pi * (speed1_rpm - speed0_rpm) / 60 / duration_s
    return w0 + rate * t, w0 * t + 0.5 * rate * t**2


def jitter(t, speed_rpm, fraction, freq_hz):
    """Sinusoidal speed jitter ``omega = w0 (1 + fraction sin(2 pi f t))``, ``phi(0) = 0``."""
    w0 = 2 * np.pi * speed_rpm / 60
    a = 2 * np.pi * freq_hz
    return w0 * (1 + fraction * np.sin(a * t)), w0 * (t + fraction * (1 - np.cos(a * t)) / a)
