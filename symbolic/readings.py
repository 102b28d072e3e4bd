"""The named readings of the printed wall terms: which value each open switch takes, and why; and the
switches between the derived laws and the computable printed forms no reading sets.

Three choices in the wall terms are open or misprinted in the paper (the grouping of B in
(17), the length that multiplies B, the prefactor of G2); a fourth, the factor of mu_w in
the wall dissipation, is a stated approximation.  :mod:`symbolic.wall` writes each choice as
a symbol (``B_READINGS``, ``B_LENGTHS``, ``G2_PREFACTORS``, ``WALL_FRICTION``); a *reading*
names one value for each.  The derivation report (§7) shows every combination; the numeric
package takes these definitions from the generated index (``bvp_chute._generated``), so they
are stated here once.
"""
from __future__ import annotations

#: The switches a reading sets, in order.
SWITCHES = ("b_reading", "b_length", "g2_prefactor", "wall_friction")

#: Switches between a derived form and a printed one that contradicts it but can be computed.  A
#: reading takes the first, derived, value unless its ``forms`` say otherwise (``printed`` takes every
#: printed one); each can also be set on its own.  name -> (the parameter of the generated system,
#: {value: its number}); the first value is the default.
FORM_SWITCHES = {
    "f0_collision": ("f0_mu", {"nu": 0.0, "mu": 1.0}),
    "f3_bracket": ("f3_nu", {"nu2_chi": 0.0, "nu_chi": 1.0}),
    "f3_coefficient": ("f3_rounded", {"derived": 0.0, "printed": 1.0}),
    "wall_energy_sign": ("q_sign", {"derived": 1.0, "printed": -1.0}),
    "shear_rate": ("shear_54", {"eq38": 0.0, "eq54": 1.0}),
}
#: name -> its default (derived) value
FORM_DEFAULTS = {k: next(iter(v)) for k, (_, v) in FORM_SWITCHES.items()}

#: Misprints no reading uses and no switch offers: each is impossible or a convention that
#: contradicts the laws it comes from (the errata table of the derivation report).  ``printed``
#: keeps every other term as printed, bulk and wall.
UNREADABLE_MISPRINTS = (
    ("(17) sin(theta)", "cannot be computed: (1 + d_hat)/(1 + s_hat) exceeds 1 for every wall of the paper "
     "(1.43 for figure 3); the geometry of figure 1 gives (1 + s_hat)/(1 + d_hat)"),
    ("(25), (13) sign convention", "compressive-positive N, S and M = lambda.tau contradict the "
     "tensile-positive (7); N = -tau_yy, S = tau_xy, M = -lambda.tau are used"),
    ("(19), (20)", "t t + t t for the tangent projector t t + l l (not rotation-invariant about "
     "lambda); t t + l l is used"),
)

#: The one solidus rule ``printed`` applies to every inline fraction of the paper: a juxtaposed
#: product after a solidus belongs to the denominator (a/bc = a/(bc)), the rule of the AIP and APS
#: style manuals.  The only inline fractions with a product after the solidus are the two of (17),
#: B = pi(1 + 5/8 nu chi)/12 sqrt 2: the rule reads both, 5/(8 nu chi) and /(12 sqrt 2), which is
#: the grouping ``inverse``.  (Read left to right instead, both give (5/8) nu chi and sqrt 2/12:
#: ``sqrt2_up``.  ``printed_wall`` mixes the two rules: (5/8) nu chi but /(12 sqrt 2).)
SOLIDUS_RULE = ("a juxtaposed product after a solidus belongs to the denominator, a/bc = a/(bc) "
                "(AIP and APS style); in (17) it gives B = pi(1 + 5/(8 nu chi))/(12 sqrt 2), the grouping 'inverse'")

#: Every printed form of the bulk and of the wall's energy flux (the values ``printed`` takes).
PRINTED_FORMS = {"f0_collision": "mu", "f3_bracket": "nu_chi", "f3_coefficient": "printed",
                 "wall_energy_sign": "printed", "shear_rate": "eq54"}

#: name -> switches, forms (the form switches it sets; the rest derived), kind, summary and (for the
#: as-printed readings) the misprints it does not use.
READINGS = {
    "derived": {
        "switches": {"b_reading": "inverse", "b_length": "d", "g2_prefactor": "sigma0_over_d",
                     "wall_friction": "paper"},
        "forms": {},
        "kind": "derivation",
        "summary": "what the derivation decides: B = pi(1 + 5/(8 nu chi))/(12 sqrt 2), whose dilute limit "
                   "B nu chi -> 5 pi/(96 sqrt 2) = 0.1157 is the kinetic one (B14); B multiplies d/sigma_0 as "
                   "(B14)-(B15) carry it; G2's prefactor sigma_0/d from the scaling eta = y/d; the wall friction "
                   "2 mu_w of (15) (the paper's stated approximation pi/4 ~ 1 of (B24), not a misprint)",
        "exceptions": (),
    },
    "printed": {
        "switches": {"b_reading": "inverse", "b_length": "sigma", "g2_prefactor": "sigma0_over_sigma",
                     "wall_friction": "paper"},
        "forms": PRINTED_FORMS,
        "kind": "as printed",
        "summary": "every computable term as printed, bulk and wall, with one solidus rule (SOLIDUS_RULE): "
                   "B = pi(1 + 5/(8 nu chi))/(12 sqrt 2) of (17), B sigma/sigma_0 as in (16) and (46), G2's "
                   "prefactor sigma_0/sigma as in (46), 2 mu_w as in (15); 4 mu chi in F0 (34), nu chi and 0.1422 "
                   "in F3 (37), the sign of (47)/(50), the shear rate of (54)",
        "exceptions": UNREADABLE_MISPRINTS,
    },
    "printed_wall": {
        "switches": {"b_reading": "linear", "b_length": "sigma", "g2_prefactor": "sigma0_over_sigma",
                     "wall_friction": "paper"},
        "forms": {},
        "kind": "as printed (wall only)",
        "summary": "the derived bulk with the wall terms as printed: B = pi(1 + (5/8) nu chi)/(12 sqrt 2) (the "
                   "solidus of 5/8 read left to right, that of /12 sqrt 2 not: two rules), B sigma/sigma_0 as in "
                   "(16) and (46), G2's prefactor sigma_0/sigma as in (46), 2 mu_w as in (15); F0, F3, the sign "
                   "of (50) and the shear rate derived (the reading called 'printed' before the lattice study)",
        "exceptions": UNREADABLE_MISPRINTS,
    },
    "paper_fit": {
        "switches": {"b_reading": "inverse", "b_length": "d", "g2_prefactor": "sigma0_over_sigma",
                     "wall_friction": "paper"},
        "forms": {},
        "kind": "calibration",
        "summary": "a calibration, not a derivation: the combination of switches whose dense state of figure 10 "
                   "meets the paper's stated pair (H/d, mean nu) = (14, 0.444) with H taken at nu = 1e-3 (the "
                   "derived reading with G2's printed prefactor sigma_0/sigma); fitted to one datum",
        "exceptions": (),
    },
}
DEFAULT_READING = "derived"
