"""§3 of the report: the bumpy wall, (13)-(20) and (43)-(50), derived against printed.

Errata rows added here: 1, 5-11, 16e, N3, N6, N10.
"""
from __future__ import annotations

import re

import sympy as sp

from .. import premises as Pr
from .. import printed as Pm
from .. import wall as Wl
from ..printed import PRINTED as P
from .checks import L, compare, fnum, ftxt, is_zero, primes, sign_word, tf
from .doc import Check, Doc, Results
from .shared import DU, DW, F0s, F3s, PAPER_GEOMETRIES, by_reading, chi, d_hat, nu, red, s_hat, w, wall


def _hats(e):
    """sigma_0, d, s in units of sigma via (17), (18): sigma_0 = (sigma + d)/2, d = d_hat sigma, s = s_hat sigma."""
    e = sp.sympify(e).subs(Pm.sigma_0, P["(17)"].expr["sigma_0"])
    return sp.factor(sp.cancel(e.subs({Pm.d_len: d_hat * Pm.sigma, Pm.s_len: s_hat * Pm.sigma})))


def section_wall(doc: Doc, R: Results):
    Wd = wall()
    doc.h("3. The bumpy wall: (13)-(20) and (43)-(50)")
    doc.p("`wall.derive_wall()` contracts (16) with the tensors (19)-(20) (tangent projector $tt + ll$) for "
          "$\\partial u_k/\\partial x_j = (du/dy)\\,\\delta_{kx}\\delta_{jy}$ and slip $v = -u_w e_x$ (wall at rest), "
          "takes $M = -\\lambda\\cdot\\tau$ (see (13) below) and non-dimensionalises with $\\eta = y/d$, writing "
          "$\\sigma_0 = L_0 d$; $\\ell$ is the length ratio multiplying $B$ and $f_w$ the wall-friction factor. "
          "Derived:")
    for lab, e in (("M_x", Wd.M[0]), ("M_y = \\hat N_w", Wd.N_wall), ("G_1", Wd.G1), ("G_2", Wd.G2),
                   ("C_w", Wd.C_w)):
        doc.eq(lab + " = " + L(primes(e)))
    g2a_e, g2b_e = Wl.G2_split()
    ok_split, _ = is_zero(g2a_e + g2b_e * Wl.B_sym - Wd.G2)
    doc.p(f"Split used by the generated code (`wall.G2_split`): $G_2 = g_{{2a}} + g_{{2b}}B$ with $g_{{2a}} = "
          f"{L(sp.simplify(g2a_e))}$, $g_{{2b}} = {L(g2b_e)}$ (sum checked: {ok_split}).")

    # (17) sin theta ------------------------------------------------------------
    st_d = Wl.sin_theta_derived()
    st_p = P["(17)"].expr["sin_theta"]
    prod = sp.simplify(st_d * st_p)
    cases = []
    for dh, sh in PAPER_GEOMETRIES:
        vd, vp = st_d.subs({d_hat: dh, s_hat: sh}), st_p.subs({d_hat: dh, s_hat: sh})
        cases.append((dh, sh, vd, vp))
    R["17"] = dict(product=prod, cases=cases, all_printed_gt1=all(vp > 1 for *_, vp in cases),
                   all_derived_le1=all(vd <= 1 for _, _, vd, _ in cases))
    dsd, ddd = sp.diff(st_d, s_hat), sp.diff(st_d, d_hat)
    dsp, ddp = sp.diff(st_p, s_hat), sp.diff(st_p, d_hat)
    R["17"]["monotone"] = dict(derived=(dsd.is_positive, ddd.is_negative), printed=(dsp.is_negative, ddp.is_positive))
    doc.check(Check("(17)", "wall angle theta", r"\sin\theta = " + L(st_d), r"\sin\theta = " + L(st_p),
                    f"printed $\\times$ derived $= {L(prod)}$: the printed value is the reciprocal. Values "
                    "(derived / printed): " + "; ".join(
                        f"$\\hat d={L(dh)}, \\hat s={L(sh)}$: {fnum(vd)} / {fnum(vp)}" for dh, sh, vd, vp in cases)
                    + f". Printed $> 1$ in every case of the paper: {R['17']['all_printed_gt1']}; derived "
                      f"$\\le 1$ in every case: {R['17']['all_derived_le1']}.", sp.simplify(st_d - st_p) == 0))
    doc.p("Roughness: derived $\\partial\\sin\\theta/\\partial\\hat s = " + L(sp.simplify(dsd))
          + "$, $\\partial\\sin\\theta/\\partial\\hat d = " + L(sp.simplify(ddd))
          + f"$: $\\theta$ grows with $\\hat s$ ({dsd.is_positive}) and falls with $\\hat d$ ({ddd.is_negative}). "
            "§6 says the wall is rougher 'when $\\hat s$ increases or $\\hat d$ decreases' and models the smooth "
            "walls by $\\hat s = 0$, $\\hat d = 10$ (derived $\\theta = "
          + fnum(sp.deg(sp.asin(st_d.subs({d_hat: 10, s_hat: 0})))) + "^\\circ$): consistent with the derived "
            "$\\theta$. §3 says 'by increasing $\\hat d$ or decreasing $\\hat s$ ... the boundary becomes "
            "effectively more rough', which is the monotonicity of the printed (17) (printed: "
          + f"$\\partial/\\partial\\hat s < 0$: {dsp.is_negative}, $\\partial/\\partial\\hat d > 0$: {ddp.is_positive}"
            "). Conclusion (xii) ('as $s/\\sigma$ decreases ... the mean velocity, the slip velocity ... "
            "decrease') contradicts the §6 discussion of figure 18 on $\\hat s$.")
    r17 = R["17"]
    R.erratum(
        "5", "(17)", "$\\sin\\theta = (1+\\hat d)/(1+\\hat s)$", "$\\sin\\theta = (1+\\hat s)/(1+\\hat d)$ (figure 1)",
        f"printed $\\times$ derived $= {L(r17['product'])}$; printed $> 1$ for all the paper's walls: "
        f"{tf(r17['all_printed_gt1'])} (e.g. $\\hat d = 1$, $\\hat s = 0.4$: {fnum(r17['cases'][0][3])}); derived "
        f"$\\le 1$ for all: {tf(r17['all_derived_le1'])}.",
        "`wall.sin_theta_derived()`; `bvp_chute.model.wall_constants` rejects $\\sin\\theta > 1$.")
    mono = r17["monotone"]
    R.erratum(
        "N3", "§3 vs §6 text", "§3: rougher 'by increasing $\\hat d$ or decreasing $\\hat s$'; (xii) on $s/\\sigma$",
        "rougher ($\\theta$ larger) as $\\hat s$ increases or $\\hat d$ decreases (§6, figures 18, 19)",
        f"derived $\\partial_{{\\hat s}}\\sin\\theta > 0$, $\\partial_{{\\hat d}}\\sin\\theta < 0$: "
        f"{tf(all(mono['derived']))}; §3's statement is the monotonicity of the printed (17): "
        f"{tf(all(mono['printed']))}.", "Derived $\\theta$; text only.")
    R.erratum(
        "N10", "§6 vs conclusion (xii)", "(xii): 'as $s/\\sigma$ decreases or $\\sigma/d$ increases, the mean "
        "velocity, the slip velocity and the fluctuation kinetic energy decrease'",
        "§6: 'when $\\hat s$ increases or $\\hat d$ decreases, the boundary becomes more rough, and both the mean "
        "and the slip velocities decrease'",
        f"$\\sigma/d$ increases is $\\hat d$ decreases: the two agree; $s/\\sigma$ decreases is $\\hat s$ decreases: "
        f"(xii) contradicts §6, whose direction is the derived roughness ($\\partial_{{\\hat s}}\\sin\\theta > 0$: "
        f"{tf(mono['derived'][0])}).", "Text only; the validation report tests (xii) both ways.", False)
    # §3 condition
    cond = P["§3 condition"].expr
    clear, _ = Pr.no_contact_condition()
    closed = Pr.no_contact_closed_form()
    ok_closed = sp.simplify(clear - closed) == 0
    d_free = sp.Symbol(r"\hat{d}")      # no sign assumption, so that the relation is shown, not decided
    at_s0 = cond.subs(d_hat, d_free).subs(s_hat, 0)
    cvals = [(dh, sh, bool(cond.subs({d_hat: dh, s_hat: sh})), float(clear.subs({d_hat: dh, s_hat: sh})))
             for dh, sh in PAPER_GEOMETRIES]
    R["cond"] = dict(values=cvals, none_hold=not any(v for _, _, v, _ in cvals),
                     all_clear=all(c_ > 0 for *_, c_ in cvals), at_s0=at_s0, ok_closed=ok_closed)
    doc.check(Check("§3", "no-contact condition",
                    r"\frac{\text{lowest point of a resting flow sphere}}{\sigma/2} = " + L(closed) + r" > 0",
                    P["§3 condition"].latex,
                    "derived from figure 1's plane (`premises.no_contact_condition`: wall spheres on the flat wall, "
                    "a flow sphere resting in a gap touches two of them at distance $\\sigma_0$; its centre is "
                    "$\\sigma/2 + \\sigma_0\\cos\\theta$ above the flat wall; the displayed form checked: "
                    f"{ok_closed}). The printed condition at $\\hat s = 0$ reads ${L(at_s0)}$: "
                    "impossible. At the paper's walls (printed holds / derived clearance): " + "; ".join(
                        f"$\\hat d={L(dh)}, \\hat s={L(sh)}$: {v} / {fnum(c_)}" for dh, sh, v, c_ in cvals)
                    + f". The printed condition fails at every wall: {R['cond']['none_hold']}; the derived clearance "
                      f"is positive at every wall: {R['cond']['all_clear']}. Not used by any equation; the code "
                      "requires $\\sin\\theta \\le 1$ ($\\hat s \\le \\hat d$).", False))
    R.erratum(
        "16e", "§3 condition", "$\\hat d < -1 + (1 + 2\\hat s)^{1/2}$",
        "$1 - \\hat d + \\sqrt{(1 + \\hat d)^2 - (1 + \\hat s)^2} > 0$ (figure 1's plane: the resting flow sphere "
        "clears the flat wall)",
        f"printed at $\\hat s = 0$: ${L(R['cond']['at_s0'])}$ (impossible); printed holds / "
        "derived clearance at the paper's walls ($\\hat d$, $\\hat s$): "
        + ", ".join(f"({ftxt(dh)}, {ftxt(sh)}) {tf(v)} / {fnum(c_, 3)}" for dh, sh, v, c_ in R["cond"]["values"])
        + f"; the derived condition holds at every wall: {tf(R['cond']['all_clear'])}.",
        "Not used by any equation; the code requires only $\\sin\\theta \\le 1$.", False)

    # (19), (20) ----------------------------------------------------------------
    lam, t, l = Wl.triad()
    ph = sp.Symbol("phi", real=True)
    t2, l2 = sp.cos(ph) * t + sp.sin(ph) * l, -sp.sin(ph) * t + sp.cos(ph) * l
    I3d, I3d_rot = Wl.I3(lam, t, l), Wl.I3(lam, t2, l2)
    I3p, I3p_rot = P["(20)"].expr(lam, t, l), P["(20)"].expr(lam, t2, l2)
    I2d, I2d_rot = Wl.I2(lam, t, l), Wl.I2(lam, t2, l2)
    I2p, I2p_rot = P["(19)"].expr(lam, t, l), P["(19)"].expr(lam, t2, l2)
    def inv(A_, B_):
        """Components equal for every rotation angle (they are quadratic in cos, sin of phi)."""
        for a_, b_ in zip(sp.flatten(A_.tolist()), sp.flatten(B_.tolist())):
            e = sp.expand(a_ - b_).subs(sp.sin(ph) ** 2, 1 - sp.cos(ph) ** 2)
            if sp.expand(e) != 0:
                return False
        return True
    inv_d = inv(I3d, I3d_rot) and inv(I2d, I2d_rot)
    inv_p = inv(I3p, I3p_rot) and inv(I2p, I2p_rot)
    Bl = Wl.B_sym * Wl.ell

    def shear_x(I2_, I3_):      # coefficient of du/dy in the x-row of [(1 + B l) I_ijk + lambda_j I_ik] du_k/dx_j
        return sp.factor(sp.cancel((1 + Bl) * I3_[0, 1, 0] + lam[1] * I2_[0, 0]))
    sh_d, sh_p = shear_x(I2d, I3d), shear_x(I2p, I3p)
    ratio_sh = sp.cancel(sh_p / sh_d)
    lab19 = re.search(r"I_\{(\w+)\}", P["(19)"].latex).group(1)
    body19 = sorted(set(re.findall(r"\\lambda_(\w)", P["(19)"].latex)))
    R["19"] = dict(inv_d=inv_d, inv_p=inv_p, ratio=ratio_sh, label=lab19, body=body19)
    doc.check(Check("(19)-(20)", "tangent projector",
                    r"t_jt_k + l_jl_k:\ \ [(1+B\ell)I_{ijk} + \lambda_jI_{ik}]_{x,y,x} = " + L(sh_d),
                    r"t_jt_k + t_jt_k:\ \ [(1+B\ell)I_{ijk} + \lambda_jI_{ik}]_{x,y,x} = " + L(sh_p),
                    f"invariant under rotations of $(t, l)$ about $\\lambda$: derived {inv_d}, printed (read "
                    f"literally, $2tt$) {inv_p}. Read literally, the shear part of $M_x$ (hence $G_2$) is multiplied "
                    f"by ${L(ratio_sh)}$. (19) is labelled $I_{{{lab19}}}$ but its body carries indices "
                    f"{', '.join(body19)} (parsed from the printed LaTeX), and (16) uses $I_{{ik}}$.", inv_p))
    r19 = R["19"]
    R.erratum(
        "6", "(19), (20)", "$t_jt_k + t_jt_k$; label $I_{ij}$", "$t_jt_k + l_jl_k$ (projector onto the wall plane); $I_{ik}$",
        f"rotation-invariant about $\\lambda$: derived {tf(r19['inv_d'])}, literal {tf(r19['inv_p'])}; the literal "
        f"reading multiplies the shear part of $M_x$ by ${L(r19['ratio'])}$; label indices {r19['label']}, body "
        f"indices {''.join(r19['body'])}.", "`wall.I2`, `wall.I3` use $tt + ll$ and indices $i, k$.")

    # (13) ----------------------------------------------------------------------
    om = sp.Symbol("omega_any", real=True)
    Nn, Sn = sp.symbols("N_pos S_any", positive=True)
    tau = sp.Matrix([[-Nn, Sn, 0], [Sn, -Nn, 0], [0, 0, -Nn]])     # tensile-positive (7): tau_yy = -P = -N
    M13 = P["(13)"].expr(lam, tau)
    My16 = Wd.N_wall.subs(Wl.omega, om)
    om_pr = sp.solve(sp.Eq(My16, M13[1]), om)[0]
    om_der = sp.solve(sp.Eq(My16, -M13[1]), om)[0]
    R["13"] = dict(om_pr=om_pr, om_der=om_der, pr_negative=bool(om_pr.is_negative),
                   der_match=sp.simplify(om_der - Wd.omega_from_N.subs(sp.Symbol("N_hat", positive=True), Nn)) == 0)
    doc.check(Check("(13)", "momentum balance at the wall", r"M = -\lambda\cdot\tau \Rightarrow M_y = N,\ M_x = -S,"
                    r"\quad \omega = " + L(om_der), P["(13)"].latex + r"\ \Rightarrow\ \omega = " + L(om_pr),
                    f"with (7) tensile-positive, $(\\lambda\\cdot\\tau)_y = \\tau_{{yy}} = -N < 0$ while (16) gives "
                    f"$M_y = {L(Wd.N_wall)} > 0$: matching needs $\\omega = {L(om_pr)}$, negative: "
                    f"{R['13']['pr_negative']}. With $M = -\\lambda\\cdot\\tau$ (the traction the wall exerts on the "
                    f"flow), $\\omega = {L(om_der)} > 0$, which is `omega_from_N` of the derivation: "
                    f"{R['13']['der_match']}.", False))
    r25 = R["25"]
    res29 = r25["printed"]["(29)"]
    k29 = sp.simplify(res29 / (red().F1 * DU**2 * w))         # the residual in terms of F1 (a number)
    res29_txt = f"{L(k29)} F_1 u'^{{2}} w" if k29.is_number else L(primes(res29))
    R.erratum(
        "1", "(25), (13)", "$N = \\tau_{yy}$, $S = -\\tau_{xy}$; $M = \\lambda\\cdot\\tau$",
        "$N = -\\tau_{yy} = P$, $S = \\tau_{xy}$; $M = -\\lambda\\cdot\\tau$ ($M_y = N$, $M_x = -S$)",
        "with (25) as printed, printed/implied for (27), (28), (30), (31): "
        + ", ".join(f"${L(r25['printed'][e])}$" for e in ("(27)", "(28)", "(30)", "(31)"))
        + f", (29) residual off by ${res29_txt}$; with the derived convention all "
          f"agree: {tf(r25['ok_derived'])}. Printed (13) with (16) needs $\\omega = {L(R['13']['om_pr'])} < 0$.",
        "`reduce_laws` uses $N = -\\tau_{yy}$, $S = \\tau_{xy}$; `derive_wall` uses $M = -\\lambda\\cdot\\tau$.")

    # (43)-(46) -------------------------------------------------------------------
    ok43, v43 = compare(Wd.N_wall, P["(43)"].expr)
    doc.check(Check("(43)", "normal stress at the wall", r"\hat N = " + L(Wd.N_wall), P["(43)"].latex, v43, ok43))
    p44 = P["(44)"].expr.subs({Pm.v_x: Wl.u_w, Pm.G1: Wd.G1, Pm.G2: Wd.G2})
    ok44, v44 = compare(Wd.S_wall, p44)
    doc.check(Check("(44)", "shear stress at the wall (v_x = u_w)", r"\hat S = " + L(primes(Wd.S_wall)),
                    P["(44)"].latex, v44 + " (with the derived $G_1$, $G_2$; this fixes their definition)", ok44))
    ok45, v45 = compare(Wd.G1, P["(45)"].expr)
    doc.check(Check("(45)", "G1", "G_1 = " + L(Wd.G1), P["(45)"].latex, v45, ok45))
    R["43"], R["44"], R["45"] = ok43, ok44, ok45
    # (46)
    G2p = _hats(P["(46)"].expr)
    G2_as_printed = Wd.G2.subs({Wl.L0: Wl.G2_PREFACTORS["sigma0_over_sigma"], Wl.ell: Wl.B_LENGTHS["sigma"]})
    ok46a, v46a = compare(G2_as_printed, G2p)
    L0_der = _hats((Pm.sigma_0 / Pm.d_len))
    L0_is = sp.simplify(L0_der - Wl.G2_PREFACTORS["sigma0_over_d"]) == 0
    L0_pr = _hats(Pm.sigma_0 / Pm.sigma)
    ratio46 = sp.simplify(L0_der / L0_pr)
    R["46"] = dict(algebra=ok46a, ratio=ratio46, L0_is=L0_is,
                   values={dh: ratio46.subs(d_hat, dh) for dh in (sp.Rational(1, 2), 1, 2, 10)})
    doc.check(Check("(46)", "G2",
                    r"G_2 = " + L(Wd.G2) + r",\quad L_0 = \sigma_0/d = " + L(L0_der),
                    P["(46)"].latex,
                    f"algebra: with $L_0 = \\sigma_0/\\sigma$ and $\\ell = \\sigma/\\sigma_0$ the derived $G_2$ equals "
                    f"the printed one ({v46a}). Prefactor: $\\eta = y/d$ turns $\\sigma_0\\,\\partial u/\\partial y$ "
                    f"into $(\\sigma_0/d)\\,d\\hat u/d\\eta$, so $L_0 = \\sigma_0/d$ (= `G2_PREFACTORS['sigma0_over_d']`: "
                    f"{L0_is}); derived/printed prefactor $= {L(ratio46)}$: "
                    + ", ".join(f"{fnum(v)} at $\\hat d = {L(k)}$" for k, v in R["46"]["values"].items())
                    + ".", False))
    r46 = R["46"]
    R.erratum(
        "7", "(46)", "prefactor $\\sigma_0/\\sigma$", "prefactor $\\sigma_0/d$ (from $\\eta = y/d$)",
        f"algebra otherwise equal: {tf(r46['algebra'])}; derived/printed $= {L(r46['ratio'])}$: "
        + ", ".join(f"{fnum(v)} at $\\hat d = {L(k)}$" for k, v in r46["values"].items()) + ".",
        f"`ModelOptions.g2_prefactor`: {by_reading('g2_prefactor')}.")
    # B length: (16) vs (B15)
    lenB16 = _hats(P["(16)"].expr["B_length"])
    lenB15 = _hats(P["(B15)"].expr["B_length"])
    ratioBl = sp.simplify(lenB15 / lenB16)
    R["Blen"] = dict(ratio=ratioBl, B14_has_dB="dB" in P["(B14)"].latex,
                     match=(sp.simplify(lenB16 - Wl.B_LENGTHS["sigma"]) == 0,
                            sp.simplify(lenB15 - Wl.B_LENGTHS["d"]) == 0))
    doc.check(Check("(16)/(B15)", "what B multiplies", r"(B15),\ (B23):\ \ 1 + B\,\frac{d}{\sigma_0} = 1 + B\,"
                    + L(lenB15), r"(16),\ (46):\ \ 1 + B\,\frac{\sigma}{\sigma_0} = 1 + B\," + L(lenB16),
                    f"(B15)/(16) $= {L(ratioBl)}$: equal only for $\\hat d = 1$. (B14) carries $d\\,B$ "
                    f"('dB' in the printed (B14): {R['Blen']['B14_has_dB']}), the origin of $B$, so $d/\\sigma_0$ is "
                    f"the consistent reading. Matches `wall.B_LENGTHS` (sigma, d): {R['Blen']['match']}.", None))
    rb = R["Blen"]
    R.erratum(
        "8", "(16), (46) vs (B15), (B23)", "$1 + B\\,\\sigma/\\sigma_0$", "$1 + B\\,d/\\sigma_0$ ((B14) carries $dB$)",
        f"(B15)/(16) $= {L(rb['ratio'])}$ (equal only for $\\hat d = 1$); $dB$ in (B14): {tf(rb['B14_has_dB'])}.",
        f"`ModelOptions.b_length`: {by_reading('b_length')}.")
    # B readings and the kinetic limit
    Bp = P["(17)"].expr["B"]
    match = {}
    for name, (bb0, bb1, bb2) in Wl.B_READINGS.items():
        match[name] = sp.simplify(Bp[name] - bb0 * (1 + bb1 * nu * chi + bb2 / (nu * chi))) == 0
    ck = Wl.B_kinetic_limit()
    ce = Pr.B_chapman_enskog_limit()
    lims = {n: sp.limit(Bp[n].subs(chi, 1) * nu, nu, 0) for n in Bp}
    R["B"] = dict(match=match, kinetic=ck, chapman_enskog=ce, limits=lims,
                  only_inverse=[n for n, v in lims.items() if v != 0] == ["inverse"],
                  ratio_inverse=sp.N(lims["inverse"] / ck),
                  inverse_is_ce=sp.simplify(lims["inverse"] - ce) == 0)
    doc.check(Check("(17)", "B, three readings",
                    r"\lim_{\nu\to 0} B\,\nu\chi = " + L(ce) + r" \approx " + fnum(ce)
                    + r"\ \ \text{((B14) matched to the Chapman-Enskog dilute viscosity)}",
                    P["(17)"].latex.split(r", \quad")[0],
                    "readings: " + "; ".join(f"`{n}` $B = {L(Bp[n])}$, $\\lim_{{\\nu\\to0}} B\\nu\\chi = "
                                             f"{fnum(lims[n])}$" for n in Bp)
                    + f". Only `inverse` has the $1/(\\nu\\chi)$ form: {R['B']['only_inverse']}, and its limit is "
                      f"the Chapman-Enskog value exactly (`premises.B_chapman_enskog_limit`, the first approximation "
                      f"$\\mu = (5/16d^2)\\,m(T/\\pi)^{{1/2}}$): {R['B']['inverse_is_ce']}. Matched instead to the "
                      f"$\\chi^{{-1}}$ part of the model's own viscosity (9)-(10) (`wall.B_kinetic_limit`) the "
                      f"coefficient is ${L(ck)} \\approx {fnum(ck)}$ ((9)'s 0.0853 is {ftxt(sp.N(ck / ce))} times "
                      f"the Chapman-Enskog coefficient). The readings agree with `wall.B_READINGS`: "
                      f"{all(match.values())}.", None))
    rB = R["B"]
    R.erratum(
        "9", "(17) B", "$B = \\pi(1 + 5/8\\nu\\chi)/12\\sqrt2$ (ambiguous)",
        f"$B\\nu\\chi \\to 5\\pi/(96\\sqrt2) = {fnum(rB['chapman_enskog'])}$ as $\\nu \\to 0$ ((B14) matched to the "
        "Chapman-Enskog dilute viscosity)",
        "$\\lim B\\nu\\chi$: " + ", ".join(f"`{k}` {fnum(v)}" for k, v in rB["limits"].items())
        + f"; only `inverse` has the $1/(\\nu\\chi)$ form: {tf(rB['only_inverse'])}, with the Chapman-Enskog "
          f"value exactly: {tf(rB['inverse_is_ce'])} (matched to the model's own 0.0853 instead: "
          f"{fnum(rB['kinetic'])}).",
        f"`ModelOptions.b_reading`: {by_reading('b_reading')}. §7 shows every grouping; "
        "`validation/readings_vs_paper_pairs.py` tests each against the stated (H/d, mean nu) pairs (20, 0.641), "
        "(6, 0.547), (23, 0.107), (14, 0.444) of figures 4, 5, 9, 10.")

    # (47)-(50) ---------------------------------------------------------------
    Nh = sp.Symbol("N_hat", positive=True)
    Kw_der = sp.expand(Nh * Wd.K_wall_over_N)                 # K_y(0) from (14), lambda inward
    lhs47 = P["(47)"].expr["lhs"].subs({Pm.S: Wl.tan_a * Nh, Pm.v_x: Wl.u_w, Pm.C_w: Wd.C_w,
                                        Wl.omega: Wd.omega_from_N})
    ok47l, _ = is_zero(lhs47 - Kw_der)
    K33 = (-F3s * Pm.N * DW).subs(Pm.N, nu * w**2 * F0s)       # (33) with (30)
    Cw_sym = sp.Symbol("C_w")
    Kw_show = Nh * (Wl.tan_a * Wl.u_w - sp.Rational(3, 2) * Cw_sym * w)
    ok_kshow, _ = is_zero(Kw_show.subs(Cw_sym, Wd.C_w) - Kw_der)
    rhs47 = P["(47)"].expr["rhs"]
    ratio47 = sp.simplify(rhs47 / K33)
    R["47"] = dict(lhs_ok=ok47l, ratio=ratio47)
    doc.check(Check("(47)", "energy balance at the wall",
                    r"\hat K_w = \hat S\hat u_w - \hat D = " + L(Kw_show) + r",\qquad \hat K_w = -F_3\hat N w' = "
                    + L(K33), P["(47)"].latex,
                    f"(displayed $\\hat K_w$ checked against the derivation with its $C_w$: {ok_kshow}) left-hand side = $\\hat K_w$ of (14) with $\\lambda$ inward and $\\omega$ from (43): {ok47l}; "
                    f"right-hand side / $\\hat K_w$ of (33) $= {L(ratio47)}$ (should be 1).", False))
    R.erratum(
        "10", "(47)", "right side $2F_3 w_w^2 (dw/d\\eta)_w$",
        "$\\hat K_w = -F_3\\hat N w' = -\\nu F_0F_3 w^2 w'$ ((14), $\\lambda$ inward, (33))",
        f"left side is $\\hat K_w$: {tf(R['47']['lhs_ok'])}; printed right side / derived $= {L(R['47']['ratio'])}$.",
        "The wall energy condition is imposed on $q = \\hat K/\\hat N$ (below); the sign of (47)/(50) as printed "
        "is a switch, `ModelOptions.wall_energy_sign = 'printed'` (§7).")
    ok48, v48 = compare(Wd.C_w.subs(Wl.fw, Wl.WALL_FRICTION["paper"]), P["(48)"].expr)
    R["48"] = ok48
    doc.check(Check("(48)", "C_w (f_w = 2)", "C_w = " + L(Wd.C_w), P["(48)"].latex, v48, ok48))
    p49 = P["(49)"].expr.subs({Pm.G1: Wd.G1, Pm.G2: Wd.G2, Pm.S: Wl.tan_a, Pm.N: 1})
    ok49, v49 = compare(Wd.slip, p49)
    R["49"] = ok49
    doc.check(Check("(49)", "slip velocity", r"\hat u_w = " + L(Wd.slip), P["(49)"].latex,
                    v49 + " (with the derived $G_1$, $G_2$ and $\\hat S/\\hat N = \\tan\\alpha$)", ok49))
    dw_der = sp.simplify(-Wd.K_wall_over_N / F3s)            # (33): K = -F3 N w'
    p50 = P["(50)"].expr.subs({Pm.S: Wl.tan_a, Pm.N: 1, Pm.v_x: Wl.u_w, Pm.C_w: Wd.C_w})
    ratio50 = sp.simplify(p50 / dw_der)
    # printed (47) + (43) solved for w'
    dw47 = sp.solve(sp.Eq(P["(47)"].expr["lhs"], P["(47)"].expr["rhs"]), DW)[0]
    dw47 = dw47.subs({Pm.S: Wl.tan_a * Nh, Pm.v_x: Wl.u_w, Pm.C_w: Wd.C_w, Wl.omega: Wd.omega_from_N})
    dw47 = sp.simplify(dw47.subs(Nh, nu * w**2 * F0s))
    ratio47_50 = sp.simplify(dw47 / p50)
    # sign: with K_w > 0 (slip work exceeds dissipation) the derived w' < 0
    Kpos = sp.Symbol("Kpos", positive=True)
    sign_der = sp.sign(sp.simplify(dw_der.subs(Wl.u_w, (Kpos + sp.Rational(3, 2) * Wd.C_w * w) / Wl.tan_a)))
    R["50"] = dict(ratio=ratio50, ratio47_50=ratio47_50, sign_der=sign_der)
    dw_der_show = -(Wl.tan_a * Wl.u_w - sp.Rational(3, 2) * Cw_sym * w) / F3s
    ok_show, _ = is_zero(dw_der_show.subs(Cw_sym, Wd.C_w) - dw_der)
    doc.check(Check("(50)", "energy boundary condition",
                    r"w'_w = -\frac{\hat K_w}{F_3\hat N_w} = " + L(dw_der_show), P["(50)"].latex,
                    f"(displayed form checked against the derivation: {ok_show}) printed/derived $= {L(ratio50)}$. "
                    f"When slip work exceeds wall dissipation ($\\hat K_w > 0$, energy flows into the flow, as §6 "
                    f"describes for $\\mu < 0.21$) the derived $w'_w$ is {sign_word(sign_der)}: $w$ falls away from the "
                    f"wall. The printed (47) with (43) would give $w'_w$ = (printed (50)) $\\times {L(ratio47_50)}$: "
                    f"(47) and (50) disagree with each other too.", False))
    r50 = R["50"]
    R.erratum(
        "11", "(50)", "$w'_w = +\\frac{1}{F_3}[(\\hat S/\\hat N)\\hat v_x - \\tfrac32 C_w w]$",
        "$w'_w = -\\frac{1}{F_3}[\\tan\\alpha\\,\\hat u_w - \\tfrac32 C_w w]$, i.e. $q(0) = \\tan\\alpha\\,\\hat u_w - "
        "\\tfrac32 C_w w$",
        f"printed/derived $= {L(r50['ratio'])}$; printed (47)+(43) give (printed (50)) $\\times {L(r50['ratio47_50'])}$; "
        f"with $\\hat K_w > 0$ the derived $w'_w$ is {sign_word(r50['sign_der'])} ($w$ falls away from the wall, as §6 "
        "describes for $\\mu < 0.21$).", "`system.build_system().wall_flux`, BC $q(0) = \\tan\\alpha\\,u - "
        "\\tfrac32 C_w w$ by default; the printed sign is a switch, `ModelOptions.wall_energy_sign = 'printed'` "
        "(§7).")
    # (42) vs (14)
    consistent42 = sp.simplify(Wd.M[0] * (-Wl.u_w) - Wd.S_wall * Wl.u_w) == 0
    R["42"] = consistent42
    doc.check(Check("(42)/(14)", "slip-velocity sign", r"v = V_b - u_w = -\hat u_w e_x,\quad M\cdot v = "
                    + L(sp.simplify(Wd.M[0] * (-Wl.u_w))), r"\hat u = \hat v_x \text{ at the wall (42)}",
                    f"(14) defines $v = V_b - u_w$ ($v_x = -\\hat u_w$ for a wall at rest) while (42)-(50) use "
                    f"$\\hat v_x = \\hat u_w > 0$; with that reading $M\\cdot v = \\hat S\\hat v_x$: {consistent42}, "
                    "so (44), (47), (49) are consistent once $\\hat v_x$ is read as $-v_x$ of (14)/(16).",
                    consistent42))
    R.erratum(
        "N6", "(14) vs (42)", "$v = V_b - u_w$ in (14), $\\hat u = \\hat v_x$ at the wall in (42)",
        "$\\hat v_x = \\hat u_w = -v_x$ of (14)", f"$M\\cdot v = \\hat S\\hat u_w$ with that reading: {tf(R['42'])}.",
        "Code: $u_w > 0$ down-slope, $v = -u_w e_x$ in (16).", None)
