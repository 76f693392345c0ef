"""The biped's force law, compiled with numba: tendons, motors, joint stops, gantry, ground contact.

One function evaluates every applied generalised force of the 12 plant coordinates
``[x, z, q_hip_l, q_knee_l, q_hip_r, q_knee_r, theta_l1, theta_l2, theta_l3, theta_r1, ...]``
(the equations are written out in ``models/biped.py``). It is compiled (numba, ``cache=True`` so
the JIT cost is paid once per machine, not per process, in a cache directory keyed by the source:
:func:`kernel_cache_dir`) because Exudyn calls it four times per
RK44 step, and in Python floats it would dominate the run time.
"""

from __future__ import annotations

import hashlib
import math
import os
from pathlib import Path

import numba
import numpy as np
from numba import njit

from models import tendon_motor_law
from models.biped_params import BipedParameters
from models.tendon_motor_law import moved_anchor, smooth_sign, stick_friction, tendon_motor

_LAW_FILE = tendon_motor_law.__file__


def kernel_cache_dir(*callers: str | Path) -> str:
    """numba cache directory of the plant kernels, named by a hash of this module's source and
    of ``callers``: the files of compiled functions that inline this module's functions.

    numba stamps a cached function with its own file only (mtime and size), so a kernel of
    compiled_physics.py that inlines a function of this module kept running the old code after
    this module was edited, until the cache files were deleted by hand. Keyed by the hash, an
    edit selects a fresh directory. The base is ``NUMBA_CACHE_DIR`` if set, else
    ``models/__pycache__``, or ``~/.cache/tendon-cosim/numba`` where that is not writable. A
    module sets it as ``numba.config.CACHE_DIR`` only while it defines its functions (numba
    picks a function's cache location when it is decorated) and restores it after, as this
    module, compiled_physics.py and exudyn_callback.py do."""
    digest = hashlib.sha256()
    for path in (__file__, _LAW_FILE, *callers):
        digest.update(Path(path).read_bytes())
    base = numba.config.CACHE_DIR or os.path.join(os.path.dirname(__file__), "__pycache__")
    if not _writable(base):  # e.g. a read-only site-packages: the user's cache instead
        base = os.path.join(os.path.expanduser("~"), ".cache", "tendon-cosim", "numba")
    return os.path.join(base, f"plant-kernels-{digest.hexdigest()[:16]}")


def _writable(directory: str) -> bool:
    """Whether ``directory`` exists and is writable, or can be created."""
    try:
        os.makedirs(directory, exist_ok=True)
    except OSError:
        return False
    return os.access(directory, os.W_OK)


_CACHE_DIR_OUTSIDE = numba.config.CACHE_DIR
numba.config.CACHE_DIR = kernel_cache_dir()

# The state and diagnostics layout, named once here (numba freezes these globals into the
# kernels; the physics interface, models/plant_physics.py, reads through the same names).
N_COORDINATES = 12
N_MOTORS = 6
Q_X, Q_Z = 0, 1
"""carriage x (m) and z (m, hip height above its gantry support)"""
Q_JOINTS = 2
"""hip and knee per leg from here: q_hip_l, q_knee_l, q_hip_r, q_knee_r (rad)"""
Q_MOTORS = 6
"""gearhead-output angle of each motor from here: l1 l2 l3 r1 r2 r3 (rad)"""

A_TENSION = 0  # (6) N
A_CURRENT = 6  # (6) A
A_NORMAL = 12  # (2) N, ground normal force per foot
A_FOOT = 14  # (4) m, foot centre in the world: x_l, z_l, x_r, z_r
A_FRICTION = 18  # (2) N, ground friction force per foot
A_EXCURSION = 20  # (6) m, tendon path excursion R[m, :] . q per motor
A_EXCURSION_RATE = 26  # (6) m/s
A_SLIP = 32  # (2) m, slip coordinate of each foot's contact point
N_AUX = 34

# indices into the packed parameter vector
(P_L1, P_L2, P_RF, P_HMIN, P_HMAX, P_KMIN, P_KMAX, P_KLIM, P_DLIM, P_RS, P_R, P_KT, P_I0, P_BV,
 P_WF, P_K, P_C, P_SLACK, P_ETA, P_N, P_FCX, P_BX, P_VX, P_HH, P_KG, P_AG, P_GH, P_KC, P_AC, P_MU,
 P_KS, P_DS, P_ETAB, P_PSW, P_VF, P_BRAKE, P_TC, P_KB, P_DB, P_BH, P_BK, P_TAPER, P_KSPR,
 P_KPRE, P_MUW, P_VW, P_FIXED, P_UNLOAD, P_SIZE) = range(49)


def pack_parameters(p: BipedParameters) -> np.ndarray:
    """The parameter vector the compiled force law reads (order of the ``P_*`` indices)."""
    vec = np.zeros(P_SIZE)
    vec[P_L1], vec[P_L2], vec[P_RF] = p.thigh_length, p.shank_length, p.foot_radius
    vec[P_HMIN], vec[P_HMAX] = p.hip_min, p.hip_max
    vec[P_KMIN], vec[P_KMAX] = p.knee_min, p.knee_max
    vec[P_KLIM], vec[P_DLIM] = p.limit_stiffness, p.limit_dissipation
    vec[P_RS], vec[P_R], vec[P_KT] = p.spool_radius, p.terminal_resistance, p.torque_constant
    vec[P_I0], vec[P_BV] = p.no_load_current, p.motor_viscous_friction
    vec[P_WF] = p.motor_friction_velocity
    vec[P_K], vec[P_C], vec[P_SLACK] = p.tendon_stiffness, p.tendon_damping, p.tendon_slack
    vec[P_ETA], vec[P_N] = p.gear_efficiency, p.gear_ratio
    vec[P_FCX], vec[P_BX], vec[P_VX] = (p.carriage_friction_force, p.carriage_viscous_friction,
                                        p.carriage_friction_velocity)
    vec[P_HH], vec[P_KG], vec[P_AG] = p.hip_height, p.support_stiffness, p.support_dissipation
    vec[P_FIXED] = 1.0 if p.vertical_support == "fixed" else 0.0
    vec[P_UNLOAD] = p.unloading_force
    vec[P_GH], vec[P_KC], vec[P_AC] = (p.ground_height, p.contact_stiffness,
                                        p.contact_dissipation)
    vec[P_MU] = p.friction_coefficient
    vec[P_KS], vec[P_DS] = p.stick_stiffness, p.stick_damping
    vec[P_ETAB], vec[P_PSW] = p.gear_efficiency_back, p.efficiency_switch_power
    vec[P_VF], vec[P_BRAKE] = p.pwm_max_voltage, 1.0 if p.decay_mode == "brake" else 0.0
    vec[P_TC], vec[P_KB], vec[P_DB] = (p.gear_coulomb_torque, p.gear_stick_stiffness,
                                       p.gear_stick_damping)
    vec[P_BH], vec[P_BK] = p.hip_damping, p.knee_damping
    vec[P_TAPER] = p.knee_arm_taper
    vec[P_KSPR], vec[P_KPRE] = p.knee_spring_stiffness, p.knee_pretension
    vec[P_MUW], vec[P_VW] = p.wrap_friction, p.wrap_friction_speed
    return vec


@njit(cache=True, error_model="numpy", inline="always")
def knee_path(q: float, lo: float, hi: float, taper: float) -> tuple:
    """Knee moment-arm profile of via-point routing: (path, factor) where the arm is
    ``factor = 1 - taper u^2`` times its value in ``routing.moment_arms``, u = -1 .. 1 from the
    knee's lower to its upper limit, and ``path`` = the integral of the factor from 0 to q (rad):
    a tendon's knee excursion is arm * path, so excursion, its rate and the torque agree
    (virtual work). ``taper`` 0 gives constant arms: path = q, factor = 1."""
    if taper == 0.0:
        return q, 1.0
    mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    u, u0 = (q - mid) / half, -mid / half
    return q - taper * half / 3.0 * (u * u * u - u0 * u0 * u0), 1.0 - taper * u * u


@njit(cache=True, error_model="numpy", inline="always")
def _stop_torque(q: float, dq: float, lo: float, hi: float, k: float, a: float) -> float:
    """Compliant joint stop beyond a limit, Hunt-Crossley like the contacts: k p (1 + a dp) of
    the penetration p > 0 (rad) growing at dp (rad/s), pushing back only (N m). Its damping
    k a p grows from zero with p, so the torque is continuous when the joint enters the stop;
    k p + d dq jumped by d dq there, an O(h) error of the fixed-step RK44 at every entry."""
    if q > hi:
        return -_hunt_crossley(q - hi, dq, k, a)
    if q < lo:
        return _hunt_crossley(lo - q, -dq, k, a)
    return 0.0


@njit(cache=True, error_model="numpy", inline="always")
def _hunt_crossley(pen: float, dpen: float, k: float, a: float) -> float:
    """Hunt-Crossley penalty force k d (1 + a dd) of a penetration d > 0 (m) growing at dd
    (m/s), clipped to push only (N). Its damping grows with d from zero, so the force is
    continuous at touch-down, unlike k d + c dd, which jumps by c dd there (an O(h) error for a
    fixed-step integrator at every touch-down) and is not the physics of a ball meeting a floor."""
    f = k * pen * (1.0 + a * dpen)
    return f if f > 0.0 else 0.0


@njit(cache=True, error_model="numpy", inline="always")
def _support_force(z: float, dz: float, k: float, a: float, fixed: float) -> float:
    """Vertical force of the gantry support on the carriage at z (m) above hip height, rising
    at dz (m/s): Hunt-Crossley from below while z < 0; above, nothing (``fixed`` 0: the legs can
    lift the carriage) or the same law mirrored (``fixed`` 1: the hip is held at its height)."""
    if z < 0.0:
        return _hunt_crossley(-z, -dz, k, a)
    if fixed > 0.5 and z > 0.0:
        return -_hunt_crossley(z, dz, k, a)
    return 0.0


# layout of the context vector: one array so that a call from Python pays for two arguments only
C_INPUTS = 0
C_PARAMS = C_INPUTS + N_MOTORS
C_ARMS = C_PARAMS + P_SIZE
C_SPLIT = C_ARMS + 6
C_FORCES = C_SPLIT + 1
C_AUX = C_FORCES + N_COORDINATES
C_ANCHOR = C_AUX + N_AUX
"""friction anchors: the slip coordinate of each foot (2, m), then each gearhead's angle (6, rad)"""
C_GEAR_ANCHOR = C_ANCHOR + 2
C_SIZE = C_GEAR_ANCHOR + N_MOTORS


def make_context(p: BipedParameters, split: bool) -> np.ndarray:
    """Context vector: inputs (zero), packed parameters, moment arms, mode, force and aux space."""
    ctx = np.zeros(C_SIZE)
    ctx[C_PARAMS:C_ARMS] = pack_parameters(p)
    ctx[C_ARMS:C_SPLIT] = np.asarray(p.routing, dtype=float).ravel()
    ctx[C_SPLIT] = 1.0 if split else 0.0
    return ctx


@njit(cache=True, error_model="numpy", inline="always")
def leg_trig(q: np.ndarray) -> tuple:
    """sin and cos of the hip angle and of the shank angle (q_hip - q_knee) of both legs:
    (sh_l, ch_l, sp_l, cp_l, sh_r, ch_r, sp_r, cp_r). Computed once per state and shared by the
    anchor update, the force law and (compiled backend) the mass matrix."""
    hl, hr = q[Q_JOINTS], q[Q_JOINTS + 2]
    phl = hl - q[Q_JOINTS + 1]
    phr = hr - q[Q_JOINTS + 3]
    return (math.sin(hl), math.cos(hl), math.sin(phl), math.cos(phl),
            math.sin(hr), math.cos(hr), math.sin(phr), math.cos(phr))


@njit(cache=True, error_model="numpy")
def evaluate(state: np.ndarray, ctx: np.ndarray) -> None:
    """Forces and diagnostics for ``state`` = [q (12), qd (12)]; results land in ``ctx``."""
    evaluate_with(state, ctx, leg_trig(state))


@njit(cache=True, error_model="numpy", inline="always")
def evaluate_with(y: np.ndarray, ctx: np.ndarray, trig: tuple) -> None:
    """:func:`evaluate` with the legs' sines and cosines (:func:`leg_trig`) given.

    Writes the generalised forces into ``ctx[C_FORCES:]`` (12) and the diagnostics into
    ``ctx[C_AUX:]``. The inputs ``ctx[C_INPUTS:]`` are the six motor voltages (V) in monolithic
    mode, the six tendon tensions (N) in split mode; the moment arms ``ctx[C_ARMS + 2 m + joint]``
    (m) are the routing matrix row-major. Everything is indexed in place, with no array slices:
    a slice costs an atomic reference count, which made up a third of the run time.
    """
    n, pp, fo, xo = N_COORDINATES, C_PARAMS, C_FORCES, C_AUX
    for i in range(N_COORDINATES):
        ctx[fo + i] = 0.0
    xd, zc, zd = y[n + Q_X], y[Q_Z], y[n + Q_Z]
    ctx[fo + Q_X] = -ctx[pp + P_FCX] * smooth_sign(xd / ctx[pp + P_VX]) - ctx[pp + P_BX] * xd
    ctx[fo + Q_Z] += _support_force(zc, zd, ctx[pp + P_KG], ctx[pp + P_AG], ctx[pp + P_FIXED])
    ctx[fo + Q_Z] += ctx[pp + P_UNLOAD]
    l1, l2, rf = ctx[pp + P_L1], ctx[pp + P_L2], ctx[pp + P_RF]
    split = ctx[C_SPLIT] > 0.5
    for leg in range(2):
        ih = Q_JOINTS + 2 * leg
        ik = ih + 1
        qh, qk, dqh, dqk = y[ih], y[ik], y[n + ih], y[n + ik]
        ctx[fo + ih] += _stop_torque(qh, dqh, ctx[pp + P_HMIN], ctx[pp + P_HMAX],
                                     ctx[pp + P_KLIM], ctx[pp + P_DLIM]) - ctx[pp + P_BH] * dqh
        ctx[fo + ik] += _stop_torque(qk, dqk, ctx[pp + P_KMIN], ctx[pp + P_KMAX],
                                     ctx[pp + P_KLIM], ctx[pp + P_DLIM]) - ctx[pp + P_BK] * dqk
        ctx[fo + ik] += ctx[pp + P_KPRE] - ctx[pp + P_KSPR] * qk
        knee_arc, knee_factor = knee_path(qk, ctx[pp + P_KMIN], ctx[pp + P_KMAX],
                                          ctx[pp + P_TAPER])
        wrap_h, wrap_k = 0.0, 0.0  # tension-weighted wrap of the tendons over hip and knee, N m
        dphi = dqh - dqk
        sh, ch, sp, cp = leg_trig_of(trig, leg)
        fx, fz, fn, slip = _foot(y, ctx, leg, trig)
        ft = 0.0
        if fn > 0.0:
            vt = xd + l1 * ch * dqh + l2 * cp * dphi + rf * dphi
            ft = -ctx[pp + P_KS] * (slip - ctx[C_ANCHOR + leg]) - ctx[pp + P_DS] * vt
            limit = ctx[pp + P_MU] * fn
            if ft > limit:
                ft = limit
            elif ft < -limit:
                ft = -limit
        ctx[fo + Q_X] += ft
        ctx[fo + Q_Z] += fn
        ctx[fo + ih] += fn * (l1 * sh + l2 * sp) + ft * (l1 * ch + l2 * cp + rf)
        ctx[fo + ik] += -fn * l2 * sp - ft * (l2 * cp + rf)
        ctx[xo + A_NORMAL + leg] = fn
        ctx[xo + A_FRICTION + leg] = ft
        ctx[xo + A_SLIP + leg] = slip
        ctx[xo + A_FOOT + 2 * leg] = fx
        ctx[xo + A_FOOT + 1 + 2 * leg] = fz
        for m in range(3):
            j = 3 * leg + m
            ah, ak = ctx[C_ARMS + 2 * m], ctx[C_ARMS + 2 * m + 1] * knee_factor
            exc = ah * qh + ctx[C_ARMS + 2 * m + 1] * knee_arc
            dexc = ah * dqh + ak * dqk
            ctx[xo + A_EXCURSION + j] = exc
            ctx[xo + A_EXCURSION_RATE + j] = dexc
            uj = ctx[C_INPUTS + j]
            if split:
                tension = uj if uj > 0.0 else 0.0
                current = 0.0
            else:
                th, dth = y[Q_MOTORS + j], y[n + Q_MOTORS + j]
                stick = stick_friction(th, dth, ctx[C_GEAR_ANCHOR + j], ctx[pp + P_TC],
                                       ctx[pp + P_KB], ctx[pp + P_DB])
                torque, _, tension, current = tendon_motor(
                    uj, th, dth, exc, dexc, 0.0, False, stick, ctx[pp + P_VF],
                    ctx[pp + P_BRAKE], ctx[pp + P_R], 1.0, ctx[pp + P_KT], ctx[pp + P_I0],
                    ctx[pp + P_BV], ctx[pp + P_WF], ctx[pp + P_N], ctx[pp + P_ETA],
                    ctx[pp + P_ETAB], ctx[pp + P_PSW], ctx[pp + P_RS], ctx[pp + P_K],
                    ctx[pp + P_C], ctx[pp + P_SLACK])
                ctx[fo + Q_MOTORS + j] = torque
            ctx[xo + A_TENSION + j] = tension
            ctx[xo + A_CURRENT + j] = current
            ctx[fo + ih] += ah * tension
            ctx[fo + ik] += ak * tension
            wrap_h += abs(ah) * tension
            wrap_k += abs(ak) * tension
        if ctx[pp + P_MUW] > 0.0:
            vw = ctx[pp + P_VW]
            ctx[fo + ih] -= ctx[pp + P_MUW] * wrap_h * smooth_sign(dqh / vw)
            ctx[fo + ik] -= ctx[pp + P_MUW] * wrap_k * smooth_sign(dqk / vw)


@njit(cache=True, error_model="numpy")
def update_anchors(state: np.ndarray, ctx: np.ndarray, reset: bool) -> None:
    """Move the friction anchors between integration steps (elastic-plastic friction).

    Feet: out of contact (or with ``reset``) the anchor sits at the foot's slip coordinate; in
    contact it stays put while the stick spring holds, and is dragged along so that the spring
    force equals mu F_n while the foot slides. Gearheads: the same with the breakaway torque as
    the limit (:func:`tendon_motor_law.moved_anchor`).
    """
    update_anchors_with(state, ctx, reset, leg_trig(state))


@njit(cache=True, error_model="numpy", inline="always")
def update_anchors_with(y: np.ndarray, ctx: np.ndarray, reset: bool, trig: tuple) -> None:
    """:func:`update_anchors` with the legs' sines and cosines (:func:`leg_trig`) given."""
    ks, mu = ctx[C_PARAMS + P_KS], ctx[C_PARAMS + P_MU]
    for leg in range(2):
        _, _, fn, slip = _foot(y, ctx, leg, trig)
        a = C_ANCHOR + leg
        if reset or fn <= 0.0 or ks <= 0.0:
            ctx[a] = slip
            continue
        reach = mu * fn / ks
        stretch = slip - ctx[a]
        if stretch > reach:
            ctx[a] = slip - reach
        elif stretch < -reach:
            ctx[a] = slip + reach
    tc, kb = ctx[C_PARAMS + P_TC], ctx[C_PARAMS + P_KB]
    for j in range(N_MOTORS):
        a = C_GEAR_ANCHOR + j
        ctx[a] = moved_anchor(y[Q_MOTORS + j], ctx[a], tc, kb, reset)


@njit(cache=True, error_model="numpy", inline="always")
def _foot(y: np.ndarray, ctx: np.ndarray, leg: int, trig: tuple) -> tuple:
    """Foot centre (x, z) in the world, normal force (N) and the slip coordinate of the contact
    point (foot x plus rolling, m) of one leg at y = [q, qd]; ``trig`` from :func:`leg_trig`."""
    n, pp = N_COORDINATES, C_PARAMS
    ih = Q_JOINTS + 2 * leg
    return _foot_of(y[ih], y[ih + 1], y[n + ih], y[n + ih + 1], y[Q_X], y[Q_Z], y[n + Q_Z],
                    ctx[pp + P_L1], ctx[pp + P_L2], ctx[pp + P_RF], ctx[pp + P_HH],
                    ctx[pp + P_GH], ctx[pp + P_KC], ctx[pp + P_AC], leg_trig_of(trig, leg))


@njit(cache=True, error_model="numpy", inline="always")
def _foot_of(qh: float, qk: float, dqh: float, dqk: float, x: float, z: float, dz: float,
             l1: float, l2: float, rf: float, hh: float, gh: float, kc: float, ac: float,
             trig: tuple) -> tuple:
    """:func:`_foot` on scalars (no array argument: each one costs an atomic reference count)."""
    phi = qh - qk
    sh, ch, sp, cp = trig
    fx = x + l1 * sh + l2 * sp
    fz = z + hh - l1 * ch - l2 * cp
    fn = 0.0
    pen = gh + rf - fz
    if pen > 0.0:
        dfz = dz + l1 * sh * dqh + l2 * sp * (dqh - dqk)
        fn = _hunt_crossley(pen, -dfz, kc, ac)
    return fx, fz, fn, fx + rf * phi


@njit(cache=True, error_model="numpy", inline="always")
def leg_trig_of(trig: tuple, leg: int) -> tuple:
    """(sin, cos) of hip and shank angle of one leg out of :func:`leg_trig`'s tuple."""
    if leg == 0:
        return trig[0], trig[1], trig[2], trig[3]
    return trig[4], trig[5], trig[6], trig[7]


# layout of the signal vector (PlantPhysics.signals): everything a unit output reads, in one array
S_Q, S_QD, S_ACC, S_AUX = 0, N_COORDINATES, 2 * N_COORDINATES, 3 * N_COORDINATES
S_HIP = S_AUX + N_AUX
S_FEET_HIP = S_HIP + 2
S_SIZE = S_FEET_HIP + 4


@njit(cache=True, error_model="numpy")
def fill_signals(q: np.ndarray, qd: np.ndarray, acc: np.ndarray, ctx: np.ndarray,
                 out: np.ndarray) -> None:
    """Signal vector: q, qd, acc (12 each), aux, hip (x, z) in the world and the feet in the
    hip frame (x_l, z_l, x_r, z_r), m; one compiled call per communication step."""
    for i in range(N_COORDINATES):
        out[S_Q + i] = q[i]
        out[S_QD + i] = qd[i]
        out[S_ACC + i] = acc[i]
    for i in range(N_AUX):
        out[S_AUX + i] = ctx[C_AUX + i]
    hx = q[Q_X]
    hz = q[Q_Z] + ctx[C_PARAMS + P_HH]
    out[S_HIP], out[S_HIP + 1] = hx, hz
    for leg in range(2):
        out[S_FEET_HIP + 2 * leg] = ctx[C_AUX + A_FOOT + 2 * leg] - hx
        out[S_FEET_HIP + 2 * leg + 1] = ctx[C_AUX + A_FOOT + 1 + 2 * leg] - hz


@njit(cache=True, error_model="numpy")
def condition_inputs(u: np.ndarray, high: float, scale: float) -> None:
    """Clip the raw inputs in place to [0, high] and multiply by ``scale`` (PWM count -> V)."""
    for i in range(u.shape[0]):
        x = u[i]
        if x < 0.0:
            x = 0.0
        elif x > high:
            x = high
        u[i] = x * scale


numba.config.CACHE_DIR = _CACHE_DIR_OUTSIDE
