"""Compiled Newmark kernel of :mod:`rvfault.dynamics.contact.solver` (numba).

Private: :func:`newmark_batch` takes seven named records (namedtuples of arrays and numbers that
:func:`~rvfault.dynamics.contact.solver.simulate_contact` prepares): :class:`Drive` the step
grid and the time histories, :class:`Linear` the linear model and its factorised effective
matrix, :class:`Elements` the sun-planet meshes and the crank load paths, :class:`Stage` the
pin geometry and contact law, :class:`Runs` the batch's loads, errors and local faults,
:class:`Outputs` the blocks it fills, :class:`Friction` the friction model (off: the
frictionless path, none of its code runs; on: the pins' friction inside the Newton iteration
through :func:`_disc_load_friction`, the friction update after each step in the step body). The fault tables are record arrays whose fields are
:data:`~rvfault.dynamics.defects.local_faults.BEARING_COLUMNS`, ``SPALL_COLUMNS`` and
``CRACK_COLUMNS`` (their dtype is part of the compiled signature, so a changed layout
recompiles instead of reading a stale cache). The equations are those of
:mod:`rvfault.dynamics.contact.model` and :mod:`rvfault.dynamics.contact.cycloid`, re-written
here with scalar loops (the tests check this path against the numpy one through the scipy
reference).

Layout: :func:`_setup` allocates the workspace, :func:`_first_step` gives the initial
acceleration and :func:`_condense` condenses the friction couples with a mesh stiffness, once
per step for the runs that share it (and for a run whose cracked tooth is in mesh, with its
own; per run it was 6 % of the friction kernel, ``benchmarks/kernel_sections.py``) (all three
inlined by numba, ``inline="always"``: as plain calls LLVM sees the workspace as foreign memory
and an inner-race bearing run changed in the 13th digit); the step
itself (the pin geometry, each run's errors and loads, the Newton iteration, the Newmark
update) and the output block stay one loop body in :func:`newmark_batch`. Cut into inlined
helpers the step was measured 3-18 % slower per section (issue 19); the output block as its
own function was measured 1.8x slower as a call (about 40 arrays passed per output sample)
and 1.3x slower inlined (16-run bench, whole process), and changed the crank-bearing estimate
by 1-2 ulp, so it stays a marked section of the body. Everything lives in this one file
because numba's disk cache checks only the file of the compiled function itself: a helper in
another module could change without the cached kernel noticing.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np
from numba import njit

TWO_PI = 2.0 * math.pi

#: The step grid: input angle Θ_in at every step, Newmark steps per output sample, the step
#: [s], the load history s(t) and the input acceleration Θ̈_in at every step.
Drive = namedtuple("Drive", "theta substeps h load_scale accel")
#: The linear model: A₀⁻¹ of the mean effective matrix, the (period-corrected) mass and its
#: inverse, damping, mean stiffness, the contact vectors (b_k, then r_k), load, motor (the
#: element motor_torque reads, ContactSystem.reading()) and rigid-body inertia vectors, the
#: carrier's and the discs' radial coordinates.
Linear = namedtuple("Linear", "A0inv Mm Minv C K0 B load_vec motor_vec inertia_vec k_mot "
                              "c_mot ic irad")
#: The time-varying linear elements: sun-planet meshes (vectors a_j, A₀⁻¹ a_j, A₀⁻¹ B,
#: mean stiffness, harmonics, phases, damping, non-zeros) and the crank load paths (orbit,
#: rotation and radial elements: vectors, stiffness, damping, non-zeros).
Elements = namedtuple("Elements", "Ua Za Zb k_mean k_harm mesh_ph c_mesh mesh_nz "
                                  "orb_vec orb_k orb_c orb_nz rot_vec rot_k rot_c rot_nz "
                                  "rad_k rad_c")
#: Gears and pins: ratio, pins, lobes, sun teeth, eccentricity, shortening coefficient,
#: pressure angle, pin circle and radius modifications, pin stiffness, damping and ramp, the
#: disc-mass table (inverse node spacing, masses).
Stage = namedtuple("Stage", "ratio zp zg z1 ecc K1 alpha_p drp drrp kn cn ramp tab_inv_dk "
                            "tab_c")
#: The batch, leading axis = run: input torques, part errors (pin, lobe, disc, eccentric,
#: hole, main, sun, planet), local faults (pin gaps, spall / bearing / crack records, slip
#: draws, per-mesh crack offsets, crack tables), and the state (q, v: the initial state in,
#: the final state out).
Runs = namedtuple("Runs", "T pin_err lobe_err disc_err ecc_err hole_err main_err sun_err "
                          "planet_err pin_gap spall brg brg_slip crack crack_s crack_tab q v")
#: Output blocks (an empty one is not written), the pin-load Fourier tables, the slots and
#: coordinates of the state histories, and the per-run summaries.
Outputs = namedtuple("Outputs", "mesh mom te mot pin crank sun pins x plm main cmg smg x_slot "
                                "x_dofs liftoff pins_min pins_sum stats pin_peak back_sum")
#: Friction (:mod:`rvfault.dynamics.contact.friction`; ``on`` False: the frictionless kernel,
#: none of the rest is read): μ_p, v_reg [m/s], e z_g [m], pin circle and pin radii [m], the
#: disc rotation coordinates and their rigid rates ρ_d, Θ̇_in at every step; the bearings
#: (relative-rotation vectors a_b, rigid rates a_b·ρ, Palmgren f0, f1, d_m, the load source
#: (kind: 0 needle, 1 support flange side, 2 support far side, 3 main; crank j; disc k)), ν
#: [m²/s], the main bearings' preload [N], the eccentrics' fractions of the support span; the
#: mesh loss (vector, rigid rate, μ_m H_v r_bs [m]); the condensation of the couples on the disc
#: rotations (A₀⁻¹Eᵀ, U A₀⁻¹Eᵀ, B A₀⁻¹Eᵀ, B A₀⁻¹Uᵀ); per-run state: σμ of every pair (the
#: lagged sign), the lagged bearing and mesh force, the mechanisms' powers; the output block
#: of the powers (pins, needle, support, main, mesh) [W].
Friction = namedtuple("Friction", "on mu v_reg ezg Rp rrp drot rho_d speed brg_vec brg_rate "
                                  "brg_f0 brg_f1 brg_dm brg_src nu preload ecc_x mesh_vec "
                                  "mesh_rate mesh_c Ze Gae Gbe BZa sig fb loss out_loss")
#: Per-step pin geometry shared by the runs, and the constant angle tables it is built from.
Geometry = namedtuple("Geometry", "l mr gap nx ny cr ct lobe cph sph cb sb cps sps kmesh "
                                  "c_off s_off c_crk s_crk c_mph s_mph cg sg")
#: Per-run state carried from step to step.
State = namedtuple("State", "a s_old sd_old Mk cnt cdm sdd_old ev_s ev_k pe le0 le1 loc")
#: Scratch of one run's step.
Scratch = namedtuple("Scratch", "Gaa Gab Gbb P Pinv Pwork PG W H kr Pr Pinvr Pworkr PGr Wr Hr "
                                "y qn Jinv Jwork fres2 F rhs u1 u2 hp eps_mesh eps_orb eps_rot "
                                "eps_rad ux uy cbuf Mtot ktl MBt Gm zq s sd Md dMs dMu dPu Jf "
                                "fres ua tmp gv zt fp Pxk Pyk fpin")


@njit(cache=True, fastmath=True)
def _disc_load(s, u, s_prev, u_prev, sd_prev, ud_prev, h, l, mr, hp, kn, cn, ramp, out):
    """The pins' loads on one disc at trial (s, u) (Newmark rates), over every pin, branch-free
    (the loop vectorises): compression-only pairs ``δ = l s + m u − h`` with the damping ramp
    of :func:`rvfault.dynamics.contact.cycloid.pin_contact_forces`.

    out: moment Σ f l, radial load Σ f m, ∂M/∂s, ∂M/∂u (= ∂P/∂s), ∂P/∂u, the pin count and
    the pins' tangent stiffness Σ k_n l². Returns the rates (ṡ, u̇)."""
    g2 = 2.0 / h
    sd = g2 * (s - s_prev) - sd_prev
    ud = g2 * (u - u_prev) - ud_prev
    inv_r = 1.0 / ramp
    M = 0.0
    P = 0.0
    dMs = 0.0
    dMu = 0.0
    dPu = 0.0
    count = 0.0
    kt = 0.0
    for i in range(l.shape[0]):
        li = l[i]
        mi = mr[i]
        d = li * s + mi * u - hp[i]
        rate = li * sd + mi * ud
        x = d * inv_r
        w = min(x, 1.0)
        f = kn * d + cn * rate * w
        a = kn + cn * (g2 * w + (rate * inv_r if x < 1.0 else 0.0))     # ∂f/∂δ along z
        on = (d > 0.0) & (f > 0.0)
        M += f * li if on else 0.0
        P += f * mi if on else 0.0
        dMs += a * li * li if on else 0.0
        dMu += a * li * mi if on else 0.0
        dPu += a * mi * mi if on else 0.0
        count += 1.0 if on else 0.0
        kt += kn * li * li if on else 0.0
    out[0] = M
    out[1] = P
    out[2] = dMs
    out[3] = dMu
    out[4] = dPu
    out[5] = count
    out[6] = kt
    return sd, ud


@njit(cache=True, fastmath=True)
def _same_state(s, u, s_prev, u_prev, sd_prev, ud_prev, s0, u0, h, l, mr, hp, kn, cn, ramp):
    """True if no pair changes state between the trial (s0, u0) and (s, u): each pair's
    contact flags (δ > 0, f > 0) agree and neither point lies in the damping ramp, where the
    force is not linear in z. Then the loads are linear between the two points and the
    Newton step from (s0, u0) was exact."""
    g2 = 2.0 / h
    sd = g2 * (s - s_prev) - sd_prev
    ud = g2 * (u - u_prev) - ud_prev
    sd0 = g2 * (s0 - s_prev) - sd_prev
    ud0 = g2 * (u0 - u_prev) - ud_prev
    bad = 0
    for i in range(l.shape[0]):
        li = l[i]
        mi = mr[i]
        d = li * s + mi * u - hp[i]
        d0 = li * s0 + mi * u0 - hp[i]
        f = kn * d + cn * (li * sd + mi * ud)
        f0 = kn * d0 + cn * (li * sd0 + mi * ud0)
        on = (d > 0.0) & (f > 0.0)
        on0 = (d0 > 0.0) & (f0 > 0.0)
        ramp_ = ((d > 0.0) & (d < ramp)) | ((d0 > 0.0) & (d0 < ramp))
        bad += 1 if (on != on0) | ramp_ else 0
    return bad == 0


@njit(cache=True, fastmath=True)
def _disc_load_friction(k, s, u, s_prev, u_prev, sd_prev, ud_prev, h, l2, mr2, hp2, kn, cn,
                        ramp, w_s2, w_u2, w_l2, fa, out, fout):
    """:func:`_disc_load` (into ``out``, the same law) and the pins' friction on the disc into
    ``fout``, with the pair weights of the step ``w_s = σμ a_s``, ``w_u = σμ a_u``,
    ``w_l = σμ L_Q`` (σ held over the step): the generalised forces along b_k (Σ f w_s)
    [N·m] and r_k (Σ f w_u) [N], the couple on the disc rotation (−Σ f w_l) [N·m], then their
    derivatives by s and u (a non-symmetric tangent: fout[3:9] = ∂G_s/∂s, ∂G_s/∂u, ∂G_u/∂s,
    ∂G_u/∂u, ∂c/∂s, ∂c/∂u). fa (2, z_p): scratch of the pairs' forces and ∂f/∂δ. Two simple
    pin loops (each vectorises). Returns the rates (ṡ, u̇)."""
    g2 = 2.0 / h
    sd = g2 * (s - s_prev) - sd_prev
    ud = g2 * (u - u_prev) - ud_prev
    inv_r = 1.0 / ramp
    M = 0.0
    P = 0.0
    dMs = 0.0
    dMu = 0.0
    dPu = 0.0
    count = 0.0
    kt = 0.0
    for i in range(l2.shape[1]):
        li = l2[k, i]
        mi = mr2[k, i]
        d = li * s + mi * u - hp2[k, i]
        rate = li * sd + mi * ud
        x = d * inv_r
        w = min(x, 1.0)
        f = kn * d + cn * rate * w
        a = kn + cn * (g2 * w + (rate * inv_r if x < 1.0 else 0.0))
        on = (d > 0.0) & (f > 0.0)
        fo = f if on else 0.0
        ao = a if on else 0.0
        fa[0, i] = fo
        fa[1, i] = ao
        M += fo * li
        P += fo * mi
        dMs += ao * li * li
        dMu += ao * li * mi
        dPu += ao * mi * mi
        count += 1.0 if on else 0.0
        kt += kn * li * li if on else 0.0
    gs = 0.0
    gu = 0.0
    c = 0.0
    dss = 0.0
    dsu = 0.0
    dus = 0.0
    duu = 0.0
    dcs = 0.0
    dcu = 0.0
    for i in range(l2.shape[1]):
        fo = fa[0, i]
        ao = fa[1, i]
        li = l2[k, i]
        mi = mr2[k, i]
        ws_ = w_s2[k, i]
        wu_ = w_u2[k, i]
        wl_ = w_l2[k, i]
        gs += fo * ws_
        gu += fo * wu_
        c -= fo * wl_
        dss += ao * ws_ * li
        dsu += ao * ws_ * mi
        dus += ao * wu_ * li
        duu += ao * wu_ * mi
        dcs -= ao * wl_ * li
        dcu -= ao * wl_ * mi
    out[0] = M
    out[1] = P
    out[2] = dMs
    out[3] = dMu
    out[4] = dPu
    out[5] = count
    out[6] = kt
    fout[0] = gs
    fout[1] = gu
    fout[2] = c
    fout[3] = dss
    fout[4] = dsu
    fout[5] = dus
    fout[6] = duu
    fout[7] = dcs
    fout[8] = dcu
    return sd, ud


@njit(cache=True, fastmath=True)
def _palmgren_m0(f0, nu, w, dm):
    """Palmgren's viscous moment M0 [N·m] at the relative speed w [rad/s]:
    :func:`rvfault.dynamics.contact.friction.palmgren_moment` with no load, in scalar form."""
    n = abs(w) * 60.0 / TWO_PI
    if n <= 0.0:
        return 0.0
    vn = nu * 1e6 * n
    d3 = (dm * 1e3) ** 3
    return (1e-7 * f0 * vn ** (2.0 / 3.0) * d3 if vn >= 2000.0 else 160e-7 * f0 * d3) * 1e-3


@njit(cache=True, fastmath=True)
def _disc_mass(kt, tab_inv_dk, tab_c):
    """Mass c [kg·m²] added along a disc's contact coordinate for the pins' tangent stiffness
    kt: linear between the nodes ``i / tab_inv_dk`` (i = 0, 1, ...) of the table ``tab_c``
    (:func:`rvfault.dynamics.contact.period_correction.disc_mass_table`), held beyond its end."""
    n_t = tab_c.shape[0]
    if n_t == 0:
        return 0.0
    x = kt * tab_inv_dk
    i = int(x)
    if i >= n_t - 1:
        return tab_c[n_t - 1]
    f = x - i
    return tab_c[i] * (1.0 - f) + tab_c[i + 1] * f


@njit(cache=True, fastmath=True)
def _local_gap(r, k, i, jj, li, cphi, sphi, pin_gap, spall):
    """Extra gap [m] of pin i on lobe jj of disc k from local faults (worn or missing pin,
    lobe spall): :func:`rvfault.dynamics.defects.local_faults.local_gap` in scalar form."""
    g = pin_gap[r, i, 0] if li > 0.0 else pin_gap[r, i, 1]
    sp = spall[r]
    depth = sp.depth
    if depth > 0.0 and k == int(sp.disc) and jj == int(sp.lobe):
        d = math.atan2(sphi, cphi) - sp.centre
        d -= TWO_PI * math.floor(d / TWO_PI + 0.5)
        ad = abs(d)
        hw = sp.half_width
        if ad < hw:
            edge = sp.edge * hw
            if ad <= hw - edge:
                g += depth
            else:
                g += depth * 0.5 * (1.0 + math.cos(math.pi * (ad - (hw - edge)) / edge))
    return g


@njit(cache=True, fastmath=True)
def _flank_profile(drive, coast, cphi, sphi, s_bottom):
    """Profile error [m] a pin at relative angle φ meets: the drive flank's for sin φ > 0, the
    coast flank's for sin φ < 0, a ramp in sin φ across the tooth-space bottom (cos φ > 0,
    |sin φ| < ``s_bottom``): :func:`rvfault.dynamics.contact.cycloid.flank_profile` in scalar
    form. Equal flanks give ``coast`` exactly (``coast + w·0``)."""
    if cphi > 0.0 and abs(sphi) < s_bottom:
        return coast + (0.5 + 0.5 * sphi / s_bottom) * (drive - coast)
    return drive if sphi > 0.0 else coast


@njit(cache=True, fastmath=True)
def _pulse(th, start, brg, r, zp, ratio):
    """Bearing-defect displacement [m] of one roller passage of run r that started at input
    angle ``start``:
    :func:`rvfault.dynamics.defects.local_faults.bearing_displacement` in scalar form."""
    b = brg[r]
    u = (th - start) / b.duration
    if u < 0.0 or u >= 1.0:
        return 0.0
    ri = b.rise
    ro = b.fall
    if u < ri:
        sh = 0.5 * (1.0 - math.cos(math.pi * u / ri))
    elif u > 1.0 - ro:
        sh = 0.5 * (1.0 + math.cos(math.pi * (u - (1.0 - ro)) / ro))
    else:
        sh = 1.0
    amp = b.amplitude
    if b.zone == 1.0:
        c = math.cos(b.zone_angle + zp * start / ratio)
        amp *= max(c, 0.0) ** b.zone_exponent
    return amp * sh


@njit(cache=True, fastmath=True)
def _invert_small(A, out, work):
    """out = A⁻¹ by Gauss-Jordan with partial pivoting (small matrices, no allocation)."""
    m = A.shape[0]
    for i in range(m):
        for j in range(m):
            work[i, j] = A[i, j]
            out[i, j] = 1.0 if i == j else 0.0
    for c in range(m):
        p = c
        for i in range(c + 1, m):
            if abs(work[i, c]) > abs(work[p, c]):
                p = i
        if p != c:
            for j in range(m):
                t = work[c, j]
                work[c, j] = work[p, j]
                work[p, j] = t
                t = out[c, j]
                out[c, j] = out[p, j]
                out[p, j] = t
        d = work[c, c]
        for j in range(m):
            work[c, j] /= d
            out[c, j] /= d
        for i in range(m):
            if i != c:
                f = work[i, c]
                if f != 0.0:
                    for j in range(m):
                        work[i, j] -= f * work[c, j]
                        out[i, j] -= f * out[c, j]


@njit(cache=True, fastmath=True)
def _solve_small(A, b):
    """b = A⁻¹ b in place by Gaussian elimination with partial pivoting (A is overwritten; small
    systems, no allocation): a quarter of the work of :func:`_invert_small` and a product."""
    m = A.shape[0]
    for c in range(m):
        p = c
        for i in range(c + 1, m):
            if abs(A[i, c]) > abs(A[p, c]):
                p = i
        if p != c:
            for j in range(c, m):
                t = A[c, j]
                A[c, j] = A[p, j]
                A[p, j] = t
            t = b[c]
            b[c] = b[p]
            b[p] = t
        inv = 1.0 / A[c, c]
        for i in range(c + 1, m):
            f = A[i, c] * inv
            if f != 0.0:
                for j in range(c + 1, m):
                    A[i, j] -= f * A[c, j]
                b[i] -= f * b[c]
    for c in range(m - 1, -1, -1):
        acc = b[c]
        for j in range(c + 1, m):
            acc -= A[c, j] * b[j]
        b[c] = acc / A[c, c]


@njit(cache=True, fastmath=True)
def _woodbury(kv, k_mean, Gaa, Gab, Gbb, Za, Zb, P, Pinv, Pwork, PG, W, H):
    """Woodbury pieces of the mesh stiffnesses kv: P = (I + ΔK Gaa)⁻¹ ΔK, W, H (in place)."""
    nc = P.shape[0]
    n = W.shape[0]
    nd = H.shape[0]
    for i in range(nc):
        for j in range(nc):
            P[i, j] = (kv[i] - k_mean) * Gaa[i, j]
        P[i, i] += 1.0
    _invert_small(P, Pinv, Pwork)
    for i in range(nc):
        for j in range(nc):
            P[i, j] = Pinv[i, j] * (kv[j] - k_mean)
    for i in range(nc):
        for k in range(nd):
            acc = 0.0
            for j in range(nc):
                acc += P[i, j] * Gab[j, k]
            PG[i, k] = acc
    for i in range(n):
        for k in range(nd):
            acc = Zb[i, k]
            for j in range(nc):
                acc -= Za[i, j] * PG[j, k]
            W[i, k] = acc
    for k in range(nd):
        for k2 in range(nd):
            acc = Gbb[k, k2]
            for j in range(nc):
                acc -= Gab[j, k] * PG[j, k2]
            H[k, k2] = acc


@njit(cache=True, fastmath=True, inline="always")
def _condense(Pu, Gae, Ze, Za, Gbe, BZa, PGe, Ve, Hc):
    """The friction couples' condensation with the mesh stiffness of ``Pu`` (in place):
    A⁻¹Eᵀ = A₀⁻¹Eᵀ − Z_a P (U A₀⁻¹Eᵀ) into ``Ve`` and B A⁻¹Eᵀ into ``Hc``."""
    nc = PGe.shape[0]
    nd = PGe.shape[1]
    for j in range(nc):
        for k in range(nd):
            acc = 0.0
            for j2 in range(nc):
                acc += Pu[j, j2] * Gae[j2, k]
            PGe[j, k] = acc
    for i in range(Ve.shape[0]):
        for k in range(nd):
            acc = Ze[i, k]
            for j in range(nc):
                acc -= Za[i, j] * PGe[j, k]
            Ve[i, k] = acc
    for i2 in range(Hc.shape[0]):
        for k in range(nd):
            acc = Gbe[i2, k]
            for j in range(nc):
                acc -= BZa[i2, j] * PGe[j, k]
            Hc[i2, k] = acc


@njit(cache=True, fastmath=True, inline="always")
def _setup(lin, el, stg, runs, out):
    """The workspace of a batch: the step's shared pin geometry and angle tables, each run's
    state (zero acceleration, errors laid out pin-contiguous so that the pin loops vectorise,
    the bearing strikes' first passage), and the scratch of one run's step."""
    R = runs.T.shape[0]
    n = lin.Mm.shape[0]
    nc = el.Ua.shape[0]
    nz = lin.B.shape[0]
    nd = nz // 2
    zp = stg.zp
    zg = stg.zg
    c_off = np.empty(nd)
    s_off = np.empty(nd)
    for k in range(nd):
        c_off[k] = math.cos(TWO_PI * k / nd)
        s_off[k] = math.sin(TWO_PI * k / nd)
    c_crk = np.empty(nc)
    s_crk = np.empty(nc)
    c_mph = np.empty(nc)
    s_mph = np.empty(nc)
    for j in range(nc):
        c_crk[j] = math.cos(TWO_PI * j / nc)
        s_crk[j] = math.sin(TWO_PI * j / nc)
        c_mph[j] = math.cos(TWO_PI * el.mesh_ph[j])
        s_mph[j] = math.sin(TWO_PI * el.mesh_ph[j])
    cg = np.empty(zp)
    sg = np.empty(zp)
    for i in range(zp):
        cg[i] = math.cos(TWO_PI * i / zp)
        sg[i] = math.sin(TWO_PI * i / zp)
    geo = Geometry(l=np.empty((nd, zp)), mr=np.empty((nd, zp)), gap=np.empty((nd, zp)),
                   nx=np.empty((nd, zp)), ny=np.empty((nd, zp)), cr=np.empty((nd, zp)),
                   ct=np.empty((nd, zp)), lobe=np.empty((nd, zp), dtype=np.int64),
                   cph=np.empty((nd, zp)), sph=np.empty((nd, zp)), cb=np.empty(nd),
                   sb=np.empty(nd), cps=np.empty(nc), sps=np.empty(nc), kmesh=np.empty(nc),
                   c_off=c_off, s_off=s_off, c_crk=c_crk, s_crk=s_crk, c_mph=c_mph,
                   s_mph=s_mph, cg=cg, sg=sg)
    # pin and lobe errors laid out pin-contiguous (the pin loops vectorise)
    pe = np.empty((R, 3, zp))
    le0 = np.empty((R, 2, nd, zg))              # profile error of the drive (0), coast (1) flank
    le1 = np.empty((R, nd, zg))
    for r in range(R):
        for i in range(zp):
            for c3 in range(3):
                pe[r, c3, i] = runs.pin_err[r, i, c3]
        for k in range(nd):
            for j in range(zg):
                le0[r, 0, k, j] = runs.lobe_err[r, k, j, 0]
                le0[r, 1, k, j] = runs.lobe_err[r, k, j, 2]
                le1[r, k, j] = runs.lobe_err[r, k, j, 1]
    # runs with a worn/missing pin or a spall: only they pay for the local gap per pin
    loc = np.zeros(R, dtype=np.bool_)
    for r in range(R):
        loc[r] = runs.spall[r].depth > 0.0
        for i in range(zp):
            if runs.pin_gap[r, i, 0] != 0.0 or runs.pin_gap[r, i, 1] != 0.0:
                loc[r] = True
    # bearing defects: start angle and index of the current roller passage of each run
    ev_s = np.empty(R)
    for r in range(R):
        ev_s[r] = runs.brg[r].start
    # disc-mass correction: c_k b_k b_kᵀ added to the mass (c_k follows the pins' stiffness);
    # on the disc rows only (the radial rows keep c = 0)
    st = State(a=np.zeros((R, n)), s_old=np.zeros((R, nz)), sd_old=np.zeros((R, nz)),
               Mk=np.zeros((R, nz)),                   # the pins' moments, then radial loads
               cnt=np.zeros((R, nd)), cdm=np.zeros((R, nz)), sdd_old=np.zeros((R, nz)),
               ev_s=ev_s, ev_k=np.zeros(R, dtype=np.int64), pe=pe, le0=le0, le1=le1, loc=loc)
    out.pins_min[:, :] = 1e9
    MBt = lin.Minv @ lin.B.T
    ws = Scratch(Gaa=el.Ua @ el.Za, Gab=el.Ua @ el.Zb, Gbb=lin.B @ el.Zb,
                 P=np.empty((nc, nc)), Pinv=np.empty((nc, nc)), Pwork=np.empty((nc, nc)),
                 PG=np.empty((nc, nz)), W=np.empty((n, nz)), H=np.empty((nz, nz)),
                 # a cracked tooth: that run's own mesh stiffness and Woodbury pieces
                 kr=np.empty(nc), Pr=np.empty((nc, nc)), Pinvr=np.empty((nc, nc)),
                 Pworkr=np.empty((nc, nc)), PGr=np.empty((nc, nz)), Wr=np.empty((n, nz)),
                 Hr=np.empty((nz, nz)),
                 y=np.empty(n), qn=np.empty(n), Jinv=np.empty((nz, nz)),
                 Jwork=np.empty((nz, nz)), fres2=np.empty(nz), F=np.empty(n), rhs=np.empty(n),
                 u1=np.empty(n), u2=np.empty(n), hp=np.empty((nd, zp)), eps_mesh=np.empty(nc),
                 eps_orb=np.empty((nc, nd)), eps_rot=np.empty((nc, nd)),
                 eps_rad=np.empty((nc, nd)), ux=np.empty(nd), uy=np.empty(nd),
                 cbuf=np.empty(7), Mtot=np.empty(nz), ktl=np.zeros(nd), MBt=MBt,
                 Gm=lin.B @ MBt, zq=np.empty(nz), s=np.empty(nz), sd=np.empty(nz),
                 Md=np.empty(nz), dMs=np.empty(nd), dMu=np.empty(nd), dPu=np.empty(nd),
                 Jf=np.empty((nz, nz)), fres=np.empty(nz), ua=np.empty(nc), tmp=np.empty(nc),
                 gv=np.empty(nz), zt=np.empty(nz), fp=np.zeros(nc), Pxk=np.zeros(nd),
                 Pyk=np.zeros(nd), fpin=np.empty(zp))
    return geo, st, ws


@njit(cache=True, fastmath=True, inline="always")
def _first_step(r, q, v, h, lin, el, stg, geo, st, ws):
    """Run r at the first sample: the contact coordinates and their rates from (q, v), the pin
    loads there, and the initial acceleration from the equations of motion (with the
    disc-mass correction's (M + Bᵀ C B)⁻¹ by the Woodbury identity)."""
    n = lin.Mm.shape[0]
    nc = el.Ua.shape[0]
    nz = lin.B.shape[0]
    nd = nz // 2
    B = lin.B
    s_old = st.s_old
    sd_old = st.sd_old
    Mk = st.Mk
    cdm = st.cdm
    a = st.a
    cbuf = ws.cbuf
    rhs = ws.rhs
    F = ws.F
    kr = ws.kr
    zq = ws.zq
    Jf = ws.Jf
    fres2 = ws.fres2
    for k in range(nz):
        sk = 0.0
        sdk = 0.0
        for i in range(n):
            sk += B[k, i] * q[r, i]
            sdk += B[k, i] * v[r, i]
        s_old[r, k] = sk
        sd_old[r, k] = sdk
    for k in range(nd):
        # evaluate with the rates: z_prev chosen so that the Newmark rate is ż
        sk = s_old[r, k]
        uk = s_old[r, nd + k]
        _disc_load(sk, uk, sk, uk, -sd_old[r, k], -sd_old[r, nd + k], h, geo.l[k],
                   geo.mr[k], ws.hp[k], stg.kn, stg.cn, stg.ramp, cbuf)
        Mk[r, k] = cbuf[0]
        Mk[r, nd + k] = cbuf[1]
        st.cnt[r, k] = cbuf[5]
        cdm[r, k] = _disc_mass(cbuf[6], stg.tab_inv_dk, stg.tab_c)
    for i in range(n):
        acc = F[i]
        for j2 in range(n):
            acc -= lin.K0[i, j2] * q[r, j2] + lin.C[i, j2] * v[r, j2]
        for k in range(nz):
            acc -= B[k, i] * Mk[r, k]
        rhs[i] = acc
    for j in range(nc):
        d = 0.0
        for i in range(n):
            d += el.Ua[j, i] * q[r, i]
        for i in range(n):
            rhs[i] -= (kr[j] - el.k_mean) * d * el.Ua[j, i]
    for i in range(n):
        acc = 0.0
        for j2 in range(n):
            acc += lin.Minv[i, j2] * rhs[j2]
        a[r, i] = acc
    # (M + Bᵀ C B)⁻¹ = M⁻¹ − M⁻¹Bᵀ (I + C G)⁻¹ C B M⁻¹, G = B M⁻¹ Bᵀ
    for k in range(nz):
        acc = 0.0
        for i in range(n):
            acc += B[k, i] * a[r, i]
        zq[k] = cdm[r, k] * acc
        for k2 in range(nz):
            Jf[k, k2] = cdm[r, k] * ws.Gm[k, k2]
        Jf[k, k] += 1.0
    _invert_small(Jf, ws.Jinv, ws.Jwork)
    for k in range(nz):
        acc = 0.0
        for k2 in range(nz):
            acc += ws.Jinv[k, k2] * zq[k2]
        fres2[k] = acc
    for i in range(n):
        acc = 0.0
        for k in range(nz):
            acc += ws.MBt[i, k] * fres2[k]
        a[r, i] -= acc
    for k in range(nz):
        acc = 0.0
        for i in range(n):
            acc += B[k, i] * a[r, i]
        st.sdd_old[r, k] = acc


@njit(cache=True, fastmath=True)
def newmark_batch(drive, lin, el, stg, runs, out, fric):
    """Integrate the batch ``runs`` over the step grid ``drive``; fills ``out`` and leaves the
    final state in ``runs.q``, ``runs.v``. The Newton statistics go to ``out.stats``
    (largest and summed iterations, failed steps).

    With ``fric.on`` the pins' friction σμF (with the normal forces of the step, implicit in
    the Newton iteration; σ lagged by one step) and the bearings' and meshes' moments (lagged
    by one step, from the last state's loads and rates) enter the equations; see
    :class:`Friction`. Off, no friction code runs."""
    theta = drive.theta
    substeps = drive.substeps
    h = drive.h
    load_scale = drive.load_scale
    accel = drive.accel
    A0inv = lin.A0inv
    Mm = lin.Mm
    C = lin.C
    B = lin.B
    load_vec = lin.load_vec
    inertia_vec = lin.inertia_vec
    irad = lin.irad
    Ua = el.Ua
    Za = el.Za
    Zb = el.Zb
    k_mean = el.k_mean
    k_harm = el.k_harm
    mesh_ph = el.mesh_ph
    mesh_nz = el.mesh_nz
    orb_vec = el.orb_vec
    orb_k = el.orb_k
    orb_nz = el.orb_nz
    rot_vec = el.rot_vec
    rot_k = el.rot_k
    rot_nz = el.rot_nz
    rad_k = el.rad_k
    ratio = stg.ratio
    zp = stg.zp
    s_bottom = math.sin(TWO_PI / zp)      # the flanks meet within one pin pitch of φ = 0
    zg = stg.zg
    z1 = stg.z1
    ecc = stg.ecc
    K1 = stg.K1
    alpha_p = stg.alpha_p
    drp = stg.drp
    drrp = stg.drrp
    kn = stg.kn
    cn = stg.cn
    ramp = stg.ramp
    tab_inv_dk = stg.tab_inv_dk
    tab_c = stg.tab_c
    T = runs.T
    disc_err = runs.disc_err
    ecc_err = runs.ecc_err
    hole_err = runs.hole_err
    main_err = runs.main_err
    sun_err = runs.sun_err
    planet_err = runs.planet_err
    pin_gap = runs.pin_gap
    spall = runs.spall
    brg = runs.brg
    brg_slip = runs.brg_slip
    crack = runs.crack
    crack_s = runs.crack_s
    crack_tab = runs.crack_tab
    liftoff = out.liftoff
    pins_min = out.pins_min
    pins_sum = out.pins_sum
    R = T.shape[0]
    n = Mm.shape[0]
    nc = Ua.shape[0]
    nz = B.shape[0]                                    # contact coordinates: s_k, then u_k
    nd = nz // 2
    n_steps = theta.shape[0] - 1
    n_h = k_harm.shape[0]
    geo, st, ws = _setup(lin, el, stg, runs, out)
    l = geo.l
    mr = geo.mr
    gap = geo.gap
    nx = geo.nx
    ny = geo.ny
    cr = geo.cr
    ct = geo.ct
    lobe = geo.lobe
    cph = geo.cph
    sph = geo.sph
    cb = geo.cb
    sb = geo.sb
    cps = geo.cps
    sps = geo.sps
    kmesh = geo.kmesh
    c_off = geo.c_off
    s_off = geo.s_off
    c_crk = geo.c_crk
    s_crk = geo.s_crk
    c_mph = geo.c_mph
    s_mph = geo.s_mph
    cg = geo.cg
    sg = geo.sg
    a = st.a
    s_old = st.s_old
    sd_old = st.sd_old
    Mk = st.Mk
    cnt = st.cnt
    cdm = st.cdm
    sdd_old = st.sdd_old
    ev_s = st.ev_s
    ev_k = st.ev_k
    pe = st.pe
    le0 = st.le0
    le1 = st.le1
    loc = st.loc
    Gaa = ws.Gaa
    Gab = ws.Gab
    Gbb = ws.Gbb
    P = ws.P
    Pinv = ws.Pinv
    Pwork = ws.Pwork
    PG = ws.PG
    W = ws.W
    H = ws.H
    kr = ws.kr
    Pr = ws.Pr
    Pinvr = ws.Pinvr
    Pworkr = ws.Pworkr
    PGr = ws.PGr
    Wr = ws.Wr
    Hr = ws.Hr
    y = ws.y
    qn = ws.qn
    F = ws.F
    rhs = ws.rhs
    u1 = ws.u1
    u2 = ws.u2
    hp = ws.hp
    eps_mesh = ws.eps_mesh
    eps_orb = ws.eps_orb
    eps_rot = ws.eps_rot
    eps_rad = ws.eps_rad
    ux = ws.ux
    uy = ws.uy
    cbuf = ws.cbuf
    Mtot = ws.Mtot
    ktl = ws.ktl
    s = ws.s
    sd = ws.sd
    Md = ws.Md
    dMs = ws.dMs
    dMu = ws.dMu
    dPu = ws.dPu
    Jf = ws.Jf
    fres = ws.fres
    ua = ws.ua
    tmp = ws.tmp
    gv = ws.gv
    zt = ws.zt
    n_tab = crack_tab.shape[1]
    n_slip = brg_slip.shape[1]
    # output blocks
    out_mesh = out.mesh
    out_mom = out.mom
    out_te = out.te
    out_mot = out.mot
    out_pin = out.pin
    out_crank = out.crank
    out_sun = out.sun
    out_pins = out.pins
    out_x = out.x
    out_plm = out.plm
    out_main = out.main
    cmg = out.cmg
    smg = out.smg
    x_slot = out.x_slot
    x_dofs = out.x_dofs
    pin_peak = out.pin_peak
    back_sum = out.back_sum
    ic = lin.ic
    motor_vec = lin.motor_vec
    k_mot = lin.k_mot
    c_mot = lin.c_mot
    c_mesh = el.c_mesh
    orb_c = el.orb_c
    rot_c = el.rot_c
    rad_c = el.rad_c
    fp = ws.fp
    Pxk = ws.Pxk
    Pyk = ws.Pyk
    fpin = ws.fpin
    q = runs.q                                         # updated in place: the final state
    v = runs.v
    it_max = 0
    it_sum = 0.0
    fails = 0
    # the record's fields as locals (an array read out of a record inside a loop costs a
    # reference count at each access)
    fon = fric.on
    f_sig = fric.sig
    f_fb = fric.fb
    f_loss = fric.loss
    out_loss = fric.out_loss
    f_speed = fric.speed
    f_drot = fric.drot
    f_Ze = fric.Ze
    f_Gae = fric.Gae
    f_Gbe = fric.Gbe
    f_BZa = fric.BZa
    f_ezg = fric.ezg
    f_Rp = fric.Rp
    f_rrp = fric.rrp
    f_mu = fric.mu
    f_vreg = fric.v_reg
    inv_vreg = 1.0 / f_vreg
    inv_ramp = 1.0 / ramp
    f_rho_d = fric.rho_d
    f_ecc_x = fric.ecc_x
    f_preload = fric.preload
    f_nu = fric.nu
    f_brg_vec = fric.brg_vec
    f_brg_rate = fric.brg_rate
    f_brg_f0 = fric.brg_f0
    f_brg_f1 = fric.brg_f1
    f_brg_dm = fric.brg_dm
    f_brg_src = fric.brg_src
    f_mesh_vec = fric.mesh_vec
    f_mesh_c = fric.mesh_c
    f_mesh_rate = fric.mesh_rate
    fdim = nd if fon else 0
    fas = np.zeros((fdim, zp))                         # friction arms a_s, a_u, L_Q per pair
    fau = np.zeros((fdim, zp))
    flq = np.zeros((fdim, zp))
    fws = np.zeros((fdim, zp))                         # σμ a_s, σμ a_u, σμ L_Q of the step
    fwu = np.zeros((fdim, zp))
    fwl = np.zeros((fdim, zp))
    fa2 = np.zeros((2, zp))
    fbuf = np.zeros(9)
    kf = np.zeros((fdim, 6))                           # ∂(G_s, G_u, c)/∂(s, u) per disc
    gf = np.zeros(nz + fdim)                           # G_s, G_u, then the couples c
    gft = np.zeros(nz + fdim)
    pf = np.zeros(nz + fdim)
    PGe = np.zeros((nc, fdim))
    Ve_s = np.zeros((n, fdim))                         # condensation with the step's P
    Hc_s = np.zeros((nz, fdim))
    Ve_r = np.zeros((n, fdim))                         # and with a cracked run's own
    Hc_r = np.zeros((nz, fdim))
    bl = np.zeros(fric.brg_vec.shape[0])
    # the non-zeros of the bearings' and the mesh loss's vectors (a few each)
    brg_nnz = np.zeros(f_brg_vec.shape[0], dtype=np.int64)
    brg_nzi = np.zeros((f_brg_vec.shape[0], n), dtype=np.int64)
    for bb in range(f_brg_vec.shape[0]):
        for i in range(n):
            if f_brg_vec[bb, i] != 0.0:
                brg_nzi[bb, brg_nnz[bb]] = i
                brg_nnz[bb] += 1
    mesh_nzi = np.zeros(n, dtype=np.int64)
    mesh_nnz = 0
    for i in range(f_mesh_vec.shape[0]):
        if f_mesh_vec[i] != 0.0:
            mesh_nzi[mesh_nnz] = i
            mesh_nnz += 1
    m0_step = np.zeros(fric.brg_vec.shape[0])

    for m in range(n_steps + 1):
        th = theta[m]
        th_h = th / ratio
        b0 = -zg * th_h
        cb0 = math.cos(b0)
        sb0 = math.sin(b0)
        cH = math.cos(th_h)
        sH = math.sin(th_h)
        cT = math.cos(th)
        sT = math.sin(th)
        for k in range(nd):                            # angle addition, no trig per disc
            cb[k] = cb0 * c_off[k] - sb0 * s_off[k]
            sb[k] = sb0 * c_off[k] + cb0 * s_off[k]
        for j in range(nc):
            cps[j] = cH * c_crk[j] - sH * s_crk[j]
            sps[j] = sH * c_crk[j] + cH * s_crk[j]
        tau = z1 * (th - th_h) / TWO_PI
        ct1 = math.cos(TWO_PI * tau)
        st1 = math.sin(TWO_PI * tau)
        for j in range(nc):
            # e^{i 2π (τ + γ_j)}, then its powers for the harmonics
            cj = ct1 * c_mph[j] - st1 * s_mph[j]
            sj = st1 * c_mph[j] + ct1 * s_mph[j]
            cp_ = cj
            sp_ = sj
            kk = k_mean
            for p in range(n_h):
                kk += k_harm[p] * cp_
                cn_ = cp_ * cj - sp_ * sj
                sp_ = sp_ * cj + cp_ * sj
                cp_ = cn_
            kmesh[j] = kk
        for k in range(nd):
            for i in range(zp):
                cphi = cb[k] * cg[i] + sb[k] * sg[i]
                sphi = sb[k] * cg[i] - cb[k] * sg[i]
                cph[k, i] = cphi
                sph[k, i] = sphi
                iS = 1.0 / math.sqrt(1.0 + K1 * K1 - 2.0 * K1 * cphi)
                l[k, i] = ecc * zg * sphi * iS
                gap[k, i] = drrp - drp * (1.0 - K1 * cphi) * iS
                nx[k, i] = (K1 * cb[k] - cg[i]) * iS
                ny[k, i] = (K1 * sb[k] - sg[i]) * iS
                mr[k, i] = -(cb[k] * nx[k, i] + sb[k] * ny[k, i])     # m = −ê_k·n̂
                cr[k, i] = (K1 * cphi - 1.0) * iS
                ct[k, i] = K1 * sphi * iS
            # lobe facing pin i: x = z_g (γ_i − θ_d)/(2π) + k/n_d, rounded, modulo z_g
            x0 = -zg * th_h / TWO_PI + k / nd + 0.5
            x0 -= zg * math.floor(x0 / zg)
            for i in range(zp):
                jj = int(x0 + zg * i / zp)                 # in [0, 2 z_g)
                if jj >= zg:
                    jj -= zg
                lobe[k, i] = jj
        if fon:
            # Palmgren's M0 of every bearing at its rigid relative speed a·ρ Θ̇_in (the
            # elastic rates add 1e-3 of it; the load part M1 and the signs are the run's)
            for bb in range(f_brg_vec.shape[0]):
                m0_step[bb] = _palmgren_m0(f_brg_f0[bb], f_nu, f_brg_rate[bb] * f_speed[m],
                                           f_brg_dm[bb])
            for k in range(nd):
                for i in range(zp):
                    iS = 1.0 / math.sqrt(1.0 + K1 * K1 - 2.0 * K1 * cph[k, i])
                    fas[k, i] = f_ezg * (cph[k, i] - K1) * iS
                    fau[k, i] = -sph[k, i] * iS
                    flq[k, i] = f_Rp / iS - f_rrp
        if m > 0:
            # Woodbury pieces of this step's mesh stiffness (shared by the runs)
            _woodbury(kmesh, k_mean, Gaa, Gab, Gbb, Za, Zb, P, Pinv, Pwork, PG, W, H)
            if fon:
                _condense(P, f_Gae, f_Ze, Za, f_Gbe, f_BZa, PGe, Ve_s, Hc_s)
        for r in range(R):
            # ---- mesh stiffness of this run (a cracked tooth in mesh lowers its mesh's)
            cracked = False
            cr_ = crack[r]
            for j in range(nc):
                kr[j] = kmesh[j]
            if cr_.kind > 0.0:
                for j in range(nc):
                    if cr_.mesh >= 0.0 and j != int(cr_.mesh):
                        continue
                    M_t = cr_.period
                    pos = tau + mesh_ph[j] + cr_.entry - cr_.tooth - crack_s[r, j]
                    pos -= M_t * math.floor(pos / M_t)
                    if pos < cr_.length:
                        x = pos / cr_.length * (n_tab - 1)
                        i0 = min(int(x), n_tab - 2)
                        fr_ = x - i0
                        drop = crack_tab[r, i0] * (1.0 - fr_) + crack_tab[r, i0 + 1] * fr_
                        kr[j] = kmesh[j] * (1.0 - drop)
                        cracked = True
            if cracked and m > 0:
                _woodbury(kr, k_mean, Gaa, Gab, Gbb, Za, Zb, Pr, Pinvr, Pworkr, PGr, Wr, Hr)
                Pu = Pr
                Wu = Wr
                Hu = Hr
                if fon:
                    _condense(Pr, f_Gae, f_Ze, Za, f_Gbe, f_BZa, PGe, Ve_r, Hc_r)
                Ve = Ve_r
                Hc = Hc_r
            else:
                Pu = P
                Wu = W
                Hu = H
                Ve = Ve_s
                Hc = Hc_s
            # ---- errors of this run at this step
            mx = main_err[r, 0] * cH - main_err[r, 1] * sH
            my = main_err[r, 0] * sH + main_err[r, 1] * cH
            # bearing defect: a displacement pulse along the bearing's load direction
            b_ = brg[r]
            kind = int(b_.kind)
            jb = int(b_.crank)
            db = 0.0
            if kind > 0:
                while ev_s[r] + b_.duration < th:
                    ev_k[r] += 1
                    ev_s[r] += b_.spacing * (1.0 + b_.slip * brg_slip[r, ev_k[r] % n_slip])
                db = _pulse(th, ev_s[r], brg, r, zp, ratio)
                if kind == 1:
                    sg_l = T[r] * load_scale[m]
                    db *= abs(sg_l) ** b_.load_exponent
                    db = db if sg_l > 0.0 else -db
                else:
                    mx += db * b_.dir_a
                    my += db * b_.dir_b
            for j in range(nc):
                hr_ = hole_err[r, j, 0]
                ht_ = hole_err[r, j, 1]
                if kind == 1 and j == jb:
                    hr_ += db * b_.dir_a
                    ht_ += db * b_.dir_b
                hx = hr_ * cps[j] - ht_ * sps[j]
                hy = hr_ * sps[j] + ht_ * cps[j]
                for k in range(nd):
                    ex = ecc_err[r, j, k, 0] * cb0 + ecc_err[r, j, k, 1] * sb0
                    ey = ecc_err[r, j, k, 0] * sb0 - ecc_err[r, j, k, 1] * cb0
                    Dx = ex + hx + mx
                    Dy = ey + hy + my
                    eps_orb[j, k] = Dx * sb[k] - Dy * cb[k]
                    eps_rot[j, k] = Dx * sps[j] - Dy * cps[j]
                    eps_rad[j, k] = -(Dx * cb[k] + Dy * sb[k])
                sx = sun_err[r, 0] * cT - sun_err[r, 1] * sT
                sy = sun_err[r, 0] * sT + sun_err[r, 1] * cT
                px = planet_err[r, j, 0] * cb0 + planet_err[r, j, 1] * sb0
                py = planet_err[r, j, 0] * sb0 - planet_err[r, j, 1] * cb0
                lx = -math.cos(alpha_p) * sps[j] + math.sin(alpha_p) * cps[j]
                ly = math.cos(alpha_p) * cps[j] + math.sin(alpha_p) * sps[j]
                eps_mesh[j] = (sx - hx - mx - px) * lx + (sy - hy - my - py) * ly
            for k in range(nd):
                # the profile's offset from the disc's centre (its runout, turning with it)
                ux[k] = disc_err[r, k, 0] * cH - disc_err[r, k, 1] * sH
                uy[k] = disc_err[r, k, 0] * sH + disc_err[r, k, 1] * cH
                # gap of every pin: h_i = gap_i − e_i (errors projected on the pin normal)
                uxk = ux[k]
                uyk = uy[k]
                for i in range(zp):                  # profile error of the flank it touches
                    hp[k, i] = _flank_profile(le0[r, 0, k, lobe[k, i]], le0[r, 1, k, lobe[k, i]],
                                              cph[k, i], sph[k, i], s_bottom)
                for i in range(zp):
                    jj = lobe[k, i]
                    hp[k, i] = gap[k, i] - (pe[r, 0, i] * cr[k, i] + pe[r, 1, i] * ct[k, i]
                                            + pe[r, 2, i] + hp[k, i]
                                            - l[k, i] * le1[r, k, jj]
                                            - (uxk * nx[k, i] + uyk * ny[k, i]))
                if loc[r]:
                    for i in range(zp):
                        hp[k, i] += _local_gap(r, k, i, lobe[k, i], l[k, i], cph[k, i],
                                               sph[k, i], pin_gap, spall)
            # load (its time history) and the rigid-body inertia load −Θ̈_in J ρ
            for i in range(n):
                F[i] = T[r] * load_scale[m] * load_vec[i] + accel[m] * inertia_vec[i]
            # error forces −k ε a on the (sparse) element vectors
            for k in range(nd):
                wr = 0.0
                wu = 0.0
                for j in range(nc):
                    wr -= rot_k[j] * eps_rot[j, k]
                    wu -= rad_k[j] * eps_rad[j, k]
                for p in range(rot_nz.shape[1]):
                    F[rot_nz[k, p]] += wr * rot_vec[k, rot_nz[k, p]]
                F[irad[k]] += wu
            for j in range(nc):
                w = -kr[j] * eps_mesh[j]
                for p in range(mesh_nz.shape[1]):
                    F[mesh_nz[j, p]] += w * Ua[j, mesh_nz[j, p]]
                for k in range(nd):
                    wo = -orb_k[j] * eps_orb[j, k]
                    for p in range(orb_nz.shape[2]):
                        F[orb_nz[j, k, p]] += wo * orb_vec[j, k, orb_nz[j, k, p]]
            if fon:
                for i in range(n):
                    F[i] += f_fb[r, i]
                if m > 0:
                    for k in range(nd):
                        for i in range(zp):
                            sg_ = f_sig[r, k, i]
                            fws[k, i] = sg_ * fas[k, i]
                            fwu[k, i] = sg_ * fau[k, i]
                            fwl[k, i] = sg_ * flq[k, i]
                    # the couples' condensation (Ve, Hc): the step's, or this run's with a
                    # cracked tooth in mesh (both from _condense above)
            if m == 0:
                _first_step(r, q, v, h, lin, el, stg, geo, st, ws)
            else:
                # ---- Newmark step: A q = F + M(4/h² q + 4/h v + a) + C(2/h q + v)
                for i in range(n):
                    u1[i] = 4.0 / (h * h) * q[r, i] + 4.0 / h * v[r, i] + a[r, i]
                    u2[i] = 2.0 / h * q[r, i] + v[r, i]
                for i in range(n):
                    acc = F[i]
                    for j2 in range(n):
                        acc += Mm[i, j2] * u1[j2] + C[i, j2] * u2[j2]
                    rhs[i] = acc
                for i in range(n):
                    acc = 0.0
                    for j2 in range(n):
                        acc += A0inv[i, j2] * rhs[j2]
                    y[i] = acc
                for j in range(nc):
                    acc = 0.0
                    for i in range(n):
                        acc += Ua[j, i] * y[i]
                    ua[j] = acc
                for j in range(nc):
                    acc = 0.0
                    for j2 in range(nc):
                        acc += Pu[j, j2] * ua[j2]
                    tmp[j] = acc
                for i in range(n):
                    acc = 0.0
                    for j in range(nc):
                        acc += Za[i, j] * tmp[j]
                    y[i] -= acc
                for k in range(nz):
                    acc = 0.0
                    for i in range(n):
                        acc += B[k, i] * y[i]
                    fres[k] = acc                      # z0
                    s[k] = s_old[r, k] + h * sd_old[r, k]
                converged = False
                it = 0
                while it < 80:
                    it += 1
                    for k in range(nd):
                        if fon:
                            sd[k], sd[nd + k] = _disc_load_friction(
                                k, s[k], s[nd + k], s_old[r, k], s_old[r, nd + k],
                                sd_old[r, k], sd_old[r, nd + k], h, l, mr, hp, kn, cn, ramp,
                                fws, fwu, fwl, fa2, cbuf, fbuf)
                            gf[k] = fbuf[0]
                            gf[nd + k] = fbuf[1]
                            gf[nz + k] = fbuf[2]
                            for c6 in range(6):
                                kf[k, c6] = fbuf[3 + c6]
                        else:
                            sd[k], sd[nd + k] = _disc_load(
                                s[k], s[nd + k], s_old[r, k], s_old[r, nd + k], sd_old[r, k],
                                sd_old[r, nd + k], h, l[k], mr[k], hp[k], kn, cn, ramp, cbuf)
                        Md[k] = cbuf[0]
                        Md[nd + k] = cbuf[1]
                        dMs[k] = cbuf[2]
                        dMu[k] = cbuf[3]
                        dPu[k] = cbuf[4]
                        cnt[r, k] = cbuf[5]
                        ktl[k] = cbuf[6]
                        # inertia c s̈ of the disc-mass correction (Newmark s̈, linear in s)
                        ck = cdm[r, k]
                        Md[k] += ck * (4.0 / (h * h) * (s[k] - s_old[r, k])
                                       - 4.0 / h * sd_old[r, k] - sdd_old[r, k])
                        dMs[k] += ck * 4.0 / (h * h)
                    # residual g = z + H G − z0 and Jacobian I + H ∂G/∂z (2x2 blocks per disc)
                    scale = 0.0
                    for i2 in range(nz):
                        acc = s[i2] - fres[i2]
                        for k2 in range(nz):
                            acc += Hu[i2, k2] * Md[k2]
                        gv[i2] = acc
                        for k in range(nd):
                            Jf[i2, k] = Hu[i2, k] * dMs[k] + Hu[i2, nd + k] * dMu[k]
                            Jf[i2, nd + k] = Hu[i2, k] * dMu[k] + Hu[i2, nd + k] * dPu[k]
                        Jf[i2, i2] += 1.0
                    if fon:
                        # the pins' friction: g −= H G_f + Hc c, J −= H ∂G_f + Hc ∂c
                        for i2 in range(nz):
                            acc = 0.0
                            for k in range(nd):
                                acc += (Hu[i2, k] * gf[k] + Hu[i2, nd + k] * gf[nd + k]
                                        + Hc[i2, k] * gf[nz + k])
                                Jf[i2, k] -= (Hu[i2, k] * kf[k, 0] + Hu[i2, nd + k] * kf[k, 2]
                                              + Hc[i2, k] * kf[k, 4])
                                Jf[i2, nd + k] -= (Hu[i2, k] * kf[k, 1]
                                                   + Hu[i2, nd + k] * kf[k, 3]
                                                   + Hc[i2, k] * kf[k, 5])
                            gv[i2] -= acc
                    _solve_small(Jf, gv)
                    damp = 0.5 if it > 30 else 1.0
                    for i2 in range(nz):
                        zt[i2] = s[i2]
                        s[i2] -= damp * gv[i2]
                    if it == 1:
                        # piecewise linear: the first step is exact if no pair changed state
                        same = True
                        for k in range(nd):
                            if not _same_state(s[k], s[nd + k], s_old[r, k], s_old[r, nd + k],
                                               sd_old[r, k], sd_old[r, nd + k], zt[k],
                                               zt[nd + k], h, l[k], mr[k], hp[k], kn, cn,
                                               ramp):
                                same = False
                                break
                        if same:
                            converged = True
                            break
                    for k in range(nd):
                        scale = max(scale, abs(s[k]))
                    # the radial rows [m] are checked against the disc rows [rad] times the
                    # pins' arm scale (e z_g): both then compare approaches [m]
                    ok = True
                    for k in range(nd):
                        if abs(gv[k]) > 1e-13 * scale + 1e-20:
                            ok = False
                        if abs(gv[nd + k]) > 1e-13 * scale * ecc * zg + 1e-20:
                            ok = False
                    if ok:
                        converged = True
                        break
                if not converged:
                    fails += 1
                # loads at the converged z: the last evaluation was at z + δ with |δ| <= 1e-13
                # |z| and the loads are piecewise linear, so their linear update is exact to
                # rounding
                for k in range(nd):
                    Mtot[k] = Md[k] - damp * (dMs[k] * gv[k] + dMu[k] * gv[nd + k])
                    Mtot[nd + k] = Md[nd + k] - damp * (dMu[k] * gv[k] + dPu[k] * gv[nd + k])
                if fon:
                    for k in range(nd):
                        gft[k] = gf[k] - damp * (kf[k, 0] * gv[k] + kf[k, 1] * gv[nd + k])
                        gft[nd + k] = gf[nd + k] - damp * (kf[k, 2] * gv[k]
                                                           + kf[k, 3] * gv[nd + k])
                        gft[nz + k] = gf[nz + k] - damp * (kf[k, 4] * gv[k]
                                                           + kf[k, 5] * gv[nd + k])
                for k in range(nz):
                    sd[k] = 2.0 / h * (s[k] - s_old[r, k]) - sd_old[r, k]
                    sddn = (4.0 / (h * h) * (s[k] - s_old[r, k]) - 4.0 / h * sd_old[r, k]
                            - sdd_old[r, k])
                    Mk[r, k] = Mtot[k] - cdm[r, k] * sddn      # the pins' moment / radial load
                    sdd_old[r, k] = sddn
                for k in range(nd):
                    cdm[r, k] = _disc_mass(ktl[k], tab_inv_dk, tab_c)
                it_max = max(it_max, it)
                it_sum += it
                for i in range(n):
                    qn[i] = y[i]
                for i in range(n):
                    acc = 0.0
                    for k in range(nz):
                        acc += Wu[i, k] * Mtot[k]
                    qn[i] -= acc
                if fon:
                    for i in range(n):
                        acc = 0.0
                        for k in range(nz):
                            acc += Wu[i, k] * gft[k]
                        for k in range(nd):
                            acc += Ve[i, k] * gft[nz + k]
                        qn[i] += acc
                for i in range(n):
                    an = 4.0 / (h * h) * (qn[i] - q[r, i]) - 4.0 / h * v[r, i] - a[r, i]
                    v[r, i] += 0.5 * h * (a[r, i] + an)
                    a[r, i] = an
                    q[r, i] = qn[i]
                for k in range(nz):
                    s_old[r, k] = s[k]
                    sd_old[r, k] = sd[k]
                for k in range(nd):
                    if cnt[r, k] == 0:
                        liftoff[r, k] += 1.0
                    pins_sum[r, k] += cnt[r, k]
                    if cnt[r, k] < pins_min[r, k]:
                        pins_min[r, k] = cnt[r, k]
            if fon:
                # ---- friction after the step (m = 0: at the start state): the pins' normal
                # forces, the power of the friction the step applied, σμ for the next step from
                # each pair's slip rate a_s ṡ + a_u u̇ − L_Q (θ̇_d + ρ_d Θ̇_in) (the regularised
                # sign −tanh(ξ̇/v_reg)); the bearing loads (the element forces on the discs, the
                # pins' resultant), their Palmgren moments and the mesh loss against each one's
                # relative rotation a·(ρ Θ̇_in + q̇) (sign regularised at the rolling speed
                # v_reg): the force the next step applies, lagged
                th_d = f_speed[m]
                p_pin = 0.0
                rx = 0.0
                ry = 0.0
                for k in range(nd):
                    sk = s_old[r, k]
                    uk = s_old[r, nd + k]
                    sdk = sd_old[r, k]
                    udk = sd_old[r, nd + k]
                    vdk = v[r, f_drot[k]] + f_rho_d[k] * th_d
                    g_s = 0.0
                    g_u = 0.0
                    g_c = 0.0
                    for i in range(zp):
                        li = l[k, i]
                        mi = mr[k, i]
                        d = li * sk + mi * uk - hp[k, i]
                        f = kn * d + cn * (li * sdk + mi * udk) * min(1.0, d * inv_ramp)
                        f = f if (d > 0.0) & (f > 0.0) else 0.0
                        xi = fas[k, i] * sdk + fau[k, i] * udk - flq[k, i] * vdk
                        p_pin += f_sig[r, k, i] * f * xi
                        xr = xi * inv_vreg
                        # tanh is ±1 in double precision beyond 19.1: skip it in steady sliding
                        sg_ = -f_mu * (math.tanh(xr) if abs(xr) < 20.0
                                       else (1.0 if xr > 0.0 else -1.0))
                        f_sig[r, k, i] = sg_
                        g_s += sg_ * f * fas[k, i]
                        g_u += sg_ * f * fau[k, i]
                        g_c -= sg_ * f * flq[k, i]
                        rx += f * nx[k, i]
                        ry += f * ny[k, i]
                    pf[k] = g_s
                    pf[nd + k] = g_u
                    pf[nz + k] = g_c
                # the bearings' loads: the elements' forces on disc k from crank j (orbit along
                # ô_k = −i ê_k, rotation along the crank circle's tangent ŝ_j, radial along ê_k)
                for j in range(nc):
                    fx_far = 0.0
                    fy_far = 0.0
                    fx_all = 0.0
                    fy_all = 0.0
                    for k in range(nd):
                        dq = 0.0
                        for p in range(orb_nz.shape[2]):
                            dq += orb_vec[j, k, orb_nz[j, k, p]] * q[r, orb_nz[j, k, p]]
                        dqr = 0.0
                        for p in range(rot_nz.shape[1]):
                            dqr += rot_vec[k, rot_nz[k, p]] * q[r, rot_nz[k, p]]
                        fo = orb_k[j] * (dq + eps_orb[j, k])
                        fro = rot_k[j] * (dqr + eps_rot[j, k])
                        fu = rad_k[j] * (q[r, irad[k]] + eps_rad[j, k])
                        fx = fo * sb[k] + fro * sps[j] - fu * cb[k]
                        fy = -fo * cb[k] - fro * cps[j] - fu * sb[k]
                        bl[j * nd + k] = math.sqrt(fx * fx + fy * fy)
                        fx_far += fx * f_ecc_x[k]
                        fy_far += fy * f_ecc_x[k]
                        fx_all += fx
                        fy_all += fy
                    bl[nc * nd + 2 * j] = math.sqrt((fx_all - fx_far) ** 2
                                                    + (fy_all - fy_far) ** 2)
                    bl[nc * nd + 2 * j + 1] = math.sqrt(fx_far * fx_far + fy_far * fy_far)
                bl[nc * nd + 2 * nc] = f_preload + math.sqrt(rx * rx + ry * ry)
                for i in range(n):
                    f_fb[r, i] = 0.0
                for c5 in range(5):
                    f_loss[r, c5] = 0.0
                f_loss[r, 0] = -p_pin
                for bb in range(f_brg_vec.shape[0]):
                    wb = f_brg_rate[bb] * th_d
                    for i in range(n):
                        wb += f_brg_vec[bb, i] * v[r, i]
                    Mb = m0_step[bb] + f_brg_f1[bb] * bl[bb] * f_brg_dm[bb]
                    xr = wb * 0.5 * f_brg_dm[bb] / f_vreg
                    tb = math.tanh(xr) if abs(xr) < 20.0 else (1.0 if xr > 0.0 else -1.0)
                    for p in range(brg_nnz[bb]):      # its non-zeros (exact: the others
                        i = brg_nzi[bb, p]             # would subtract ±0)
                        f_fb[r, i] -= Mb * tb * f_brg_vec[bb, i]
                    kb = f_brg_src[bb, 0]
                    f_loss[r, 1 if kb == 0 else (2 if kb < 3 else 3)] += Mb * tb * wb
                # the mesh loss μ_m H_v Σ|F_j| r_bs on the sun against the carrier
                fmesh = 0.0
                for j in range(nc):
                    dq = 0.0
                    for p in range(mesh_nz.shape[1]):
                        dq += Ua[j, mesh_nz[j, p]] * q[r, mesh_nz[j, p]]
                    fmesh += abs(kr[j] * (dq + eps_mesh[j]))
                Mb = f_mesh_c[0] * fmesh
                wb = f_mesh_rate[0] * th_d
                for i in range(n):
                    wb += f_mesh_vec[i] * v[r, i]
                xr = wb * f_mesh_c[1] / f_vreg
                tb = math.tanh(xr) if abs(xr) < 20.0 else (1.0 if xr > 0.0 else -1.0)
                for p in range(mesh_nnz):
                    i = mesh_nzi[p]
                    f_fb[r, i] -= Mb * tb * f_mesh_vec[i]
                f_loss[r, 4] = Mb * tb * wb
                if m == 0:
                    # the start's acceleration with the friction forces ΔF = f_b + Bᵀ G_f + Eᵀ c:
                    # Δa = M⁻¹ΔF − M⁻¹Bᵀ (I + C G)⁻¹ C B M⁻¹ΔF (the first step's Jinv)
                    for i in range(n):
                        u1[i] = f_fb[r, i]
                    for k in range(nz):
                        for i in range(n):
                            u1[i] += B[k, i] * pf[k]
                    for k in range(nd):
                        u1[f_drot[k]] += pf[nz + k]
                    for i in range(n):
                        acc = 0.0
                        for j2 in range(n):
                            acc += lin.Minv[i, j2] * u1[j2]
                        u2[i] = acc
                    for k in range(nz):
                        acc = 0.0
                        for i in range(n):
                            acc += B[k, i] * u2[i]
                        ws.zq[k] = cdm[r, k] * acc
                    for k in range(nz):
                        acc = 0.0
                        for k2 in range(nz):
                            acc += ws.Jinv[k, k2] * ws.zq[k2]
                        ws.fres2[k] = acc
                    for i in range(n):
                        acc = u2[i]
                        for k in range(nz):
                            acc -= ws.MBt[i, k] * ws.fres2[k]
                        a[r, i] += acc
                    for k in range(nz):
                        acc = 0.0
                        for i in range(n):
                            acc += B[k, i] * a[r, i]
                        sdd_old[r, k] = acc
            # ---- outputs
            if m % substeps != 0:
                continue
            o = m // substeps
            if (out_mesh.shape[0] > 0 or out_crank.shape[0] > 0 or out_sun.shape[0] > 0
                    or out_main.shape[0] > 0):
                for j in range(nc):
                    dq = 0.0
                    dv = 0.0
                    for i in range(n):
                        dq += Ua[j, i] * q[r, i]
                        dv += Ua[j, i] * v[r, i]
                    fp[j] = kr[j] * (dq + eps_mesh[j]) + c_mesh * dv
                    if out_mesh.shape[0] > 0:
                        out_mesh[r, j, o] = fp[j]
            if out_loss.shape[0] > 0:
                for c5 in range(5):
                    out_loss[r, c5, o] = f_loss[r, c5]
            if out_mom.shape[0] > 0:
                for k in range(nd):
                    out_mom[r, k, o] = Mk[r, k]
            if out_te.shape[0] > 0:
                out_te[r, 0, o] = q[r, ic]
            if out_mot.shape[0] > 0:
                dq = 0.0
                dv = 0.0
                for i in range(n):
                    dq += motor_vec[i] * q[r, i]
                    dv += motor_vec[i] * v[r, i]
                out_mot[r, 0, o] = k_mot * dq + c_mot * dv
            if out_pins.shape[0] > 0:
                for k in range(nd):
                    out_pins[r, k, o] = cnt[r, k]
            if out_x.shape[0] > 0:
                # slots of angle, velocity, acceleration in out_x (−1: not stored), of the
                # coordinates x_dofs
                for p in range(x_dofs.shape[0]):
                    i = x_dofs[p]
                    if x_slot[0] >= 0:
                        out_x[r, x_slot[0], p, o] = q[r, i]
                    if x_slot[1] >= 0:
                        out_x[r, x_slot[1], p, o] = v[r, i]
                    if x_slot[2] >= 0:
                        out_x[r, x_slot[2], p, o] = a[r, i]
            n_mom = out_plm.shape[2]
            if (out_pin.shape[0] > 0 or out_crank.shape[0] > 0 or out_plm.shape[0] > 0
                    or out_main.shape[0] > 0):
                for k in range(nd):
                    Pxk[k] = 0.0
                    Pyk[k] = 0.0
                    sk = s_old[r, k]
                    sdk = sd_old[r, k]
                    uk = s_old[r, nd + k]
                    udk = sd_old[r, nd + k]
                    px_ = 0.0
                    py_ = 0.0
                    sgn = T[r] * load_scale[m]
                    peak = 0.0
                    back = 0.0
                    for i in range(zp):
                        li = l[k, i]
                        mi = mr[k, i]
                        d = li * sk + mi * uk - hp[k, i]
                        f = kn * d + cn * (li * sdk + mi * udk) * min(1.0, d / ramp)
                        f = f if (d > 0.0) & (f > 0.0) else 0.0
                        fpin[i] = f
                        if fon:
                            # and the friction σμF t̂ (t̂ = ẑ×n̂), σμ of this state's slip rate
                            # (set after the step): the pin's whole force on the disc
                            sgm = f_sig[r, k, i]
                            px_ += f * (nx[k, i] - sgm * ny[k, i])
                            py_ += f * (ny[k, i] + sgm * nx[k, i])
                        else:
                            px_ += f * nx[k, i]
                            py_ += f * ny[k, i]
                        peak = max(peak, f)
                        back += 1.0 if (f > 0.0) & (li * sgn < 0.0) else 0.0
                    if pin_peak.shape[0] > 0:
                        pin_peak[r, k] = max(pin_peak[r, k], peak)
                        back_sum[r, k] += back
                    Pxk[k] = px_
                    Pyk[k] = py_
                    for mm in range(n_mom if out_plm.shape[0] > 0 else 0):
                        acc_c = 0.0
                        acc_s = 0.0
                        for i in range(zp):
                            acc_c += fpin[i] * cmg[mm, i]
                            acc_s += fpin[i] * smg[mm, i]
                        out_plm[r, k, mm, 0, o] = acc_c
                        out_plm[r, k, mm, 1, o] = acc_s
                    if out_pin.shape[0] > 0:
                        out_pin[r, k, 0, o] = -Pxk[k]
                        out_pin[r, k, 1, o] = -Pyk[k]
                if out_main.shape[0] > 0:
                    # force balance of carrier, cranks and discs (their translational inertia
                    # neglected): main bearings on the housing = Σ_k P_k + Σ_j F_pj l̂_j
                    mbx = 0.0
                    mby = 0.0
                    for k in range(nd):
                        mbx += Pxk[k]
                        mby += Pyk[k]
                    for j in range(nc):
                        mbx += fp[j] * (-math.cos(alpha_p) * sps[j] + math.sin(alpha_p) * cps[j])
                        mby += fp[j] * (math.cos(alpha_p) * cps[j] + math.sin(alpha_p) * sps[j])
                    out_main[r, 0, o] = mbx
                    out_main[r, 1, o] = mby
                if out_crank.shape[0] > 0:
                    for j in range(nc):
                        lx = -math.cos(alpha_p) * sps[j] + math.sin(alpha_p) * cps[j]
                        ly = math.cos(alpha_p) * cps[j] + math.sin(alpha_p) * sps[j]
                        Rx = fp[j] * lx
                        Ry = fp[j] * ly
                        for k in range(nd):
                            dq = 0.0
                            dv = 0.0
                            dqr = 0.0
                            dvr = 0.0
                            for i in range(n):
                                dq += orb_vec[j, k, i] * q[r, i]
                                dv += orb_vec[j, k, i] * v[r, i]
                                dqr += rot_vec[k, i] * q[r, i]
                                dvr += rot_vec[k, i] * v[r, i]
                            fo = orb_k[j] * (dq + eps_orb[j, k]) + orb_c[j, k] * dv
                            fr = rot_k[j] * (dqr + eps_rot[j, k]) + rot_c[j] * dvr
                            # the radial element: the disc pushes the eccentric along ê_k
                            fu = (rad_k[j] * (q[r, irad[k]] + eps_rad[j, k])
                                  + rad_c[j, k] * v[r, irad[k]])
                            # −f_orb ô_k + f_rot ŝ_j + f_rad ê_k
                            Rx += -fo * sb[k] + fr * (-sps[j]) + fu * cb[k]
                            Ry += fo * cb[k] + fr * cps[j] + fu * sb[k]
                        out_crank[r, j, 0, o] = Rx
                        out_crank[r, j, 1, o] = Ry
            if out_sun.shape[0] > 0:
                sxr = 0.0
                syr = 0.0
                for j in range(nc):
                    lx = -math.cos(alpha_p) * sps[j] + math.sin(alpha_p) * cps[j]
                    ly = math.cos(alpha_p) * cps[j] + math.sin(alpha_p) * sps[j]
                    sxr -= fp[j] * lx
                    syr -= fp[j] * ly
                out_sun[r, 0, o] = sxr
                out_sun[r, 1, o] = syr
    out.stats[0] = it_max
    out.stats[1] = it_sum
    out.stats[2] = fails
    out.stats[3] = 0.0
