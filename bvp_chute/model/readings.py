"""Named readings of the printed wall terms, the switches to the computable printed forms, and
``ModelOptions``: which model a scene computes.

The readings themselves (which value each open switch takes, and why) are defined once, in
``symbolic/readings.py``, and reach this package through the generated index; the
derivation report (§7) shows every combination.  Nothing here imports SymPy.
"""
from __future__ import annotations

from dataclasses import dataclass

from .. import _generated as gen
from ..spec import Choice, Flag
from .closures import RADIAL_DISTRIBUTIONS

#: What each switch allows (the generated index lists the values).
SWITCHES = {
    "b_reading": Choice(tuple(gen.B_READINGS)),
    "b_length": Choice(gen.B_LENGTHS),
    "g2_prefactor": Choice(gen.G2_PREFACTORS),
    "wall_friction": Choice(tuple(gen.WALL_FRICTION)),
}
#: What each switch value means (for documentation and messages).
MEANINGS = {
    "b_reading": {"linear": "B = pi (1 + (5/8) nu chi) / (12 sqrt 2)",
                  "inverse": "B = pi (1 + 5/(8 nu chi)) / (12 sqrt 2)",
                  "sqrt2_up": "B = pi (1 + (5/8) nu chi) sqrt 2 / 12"},
    "b_length": {"sigma": "sigma/sigma_0 (16), (46)", "d": "d/sigma_0 (B14), (B15), (B23)"},
    "g2_prefactor": {"sigma0_over_d": "sigma_0/d (derived)", "sigma0_over_sigma": "sigma_0/sigma (printed (46))"},
    "wall_friction": {"paper": "2 mu_w, (15)", "appendix_b": "(pi/2) mu_w, (B24)"},
    "f0_collision": {"nu": "4 nu chi in F0 = P/(rho k), as (8) gives it (derived)",
                     "mu": "4 mu chi in F0, as (34) prints it"},
    "f3_bracket": {"nu2_chi": "12.12 nu^2 chi in the bracket of kappa, as (12) gives it (derived)",
                   "nu_chi": "12.12 nu chi in the bracket of F3, as (37) prints it"},
    "f3_coefficient": {"derived": "F3's coefficient (5/6) 0.0853 x 2 = 853/6000 exactly, from (9), (12)",
                       "printed": "F3's coefficient 0.1422, as (37) prints it"},
    "wall_energy_sign": {"derived": "q(0) = tan(alpha) u_w - (3/2) C_w w, the energy flux into the flow of (14)",
                         "printed": "q(0) = -(tan(alpha) u_w - (3/2) C_w w), the sign of (47), (50) as printed"},
    "shear_rate": {"eq38": "du/deta = nu w F0 tan(alpha)/F1, (38)",
                   "eq54": "du/deta = nu w tan(alpha)/F1, (54) as printed (F0 dropped); the velocity only"},
}
#: The switches between a derived form and a computable printed one (no reading sets them; each
#: defaults to its derived value): what each allows, its default, and the parameter of the one
#: generated system it sets with the number of each value (generated index, symbolic/readings.py).
FORM_SWITCHES = {name: Choice(tuple(values)) for name, (_, values) in gen.FORM_SWITCHES.items()}
FORM_DEFAULTS = dict(gen.FORM_DEFAULTS)
FORM_PARAMETERS = {name: param for name, (param, _) in gen.FORM_SWITCHES.items()}


@dataclass(frozen=True)
class Reading:
    """A named reading of the printed wall terms.

    Attributes
    ----------
    name : str
    switches : dict
        The value of each of ``SWITCHES``.
    forms : dict
        The form switches (``FORM_SWITCHES``) it sets to a printed value; the others are derived.
    kind : str
        "derivation", "as printed" or "calibration".
    summary : str
        What the reading is and why.
    exceptions : tuple of (str, str)
        For ``printed``: the printed forms it does not use, because they are impossible or
        inconsistent, as (equation, what is used instead and why).
    """

    name: str
    switches: dict
    forms: dict
    kind: str
    summary: str
    exceptions: tuple = ()


READINGS = {name: Reading(name=name, **data) for name, data in gen.READINGS.items()}
DEFAULT_READING = gen.DEFAULT_READING
SOLIDUS_RULE = gen.SOLIDUS_RULE
UNREADABLE_MISPRINTS = gen.UNREADABLE_MISPRINTS

#: What the other fields of ModelOptions allow.
MODEL_FIELDS = {
    "reading": Choice(tuple(READINGS)),
    "radial_distribution": Choice(tuple(RADIAL_DISTRIBUTIONS)),
    "concentration_gradient_flux": Flag(),
}


@dataclass(frozen=True, init=False)
class ModelOptions:
    """Which model a scene computes: a named reading, the closures, and any switch overrides.

    ``ModelOptions()`` is the ``derived`` reading; ``ModelOptions(reading="printed")`` or
    ``ModelOptions.preset("printed")`` another.  A switch given next to a reading overrides
    it (``ModelOptions(reading="derived", b_reading="linear")``) and is recorded in
    ``overrides``; every output records the reading's name and the resolved switches
    (:meth:`record`).  ``dataclasses.replace(m, reading="printed")`` keeps the overrides.

    Attributes
    ----------
    reading : {"derived", "printed", "printed_wall", "paper_fit"}
        See ``READINGS``.  ``derived`` (default) is what the derivation decides; ``printed``
        every computable term as printed, bulk and wall, (17) read by one solidus rule
        (``SOLIDUS_RULE``; less the misprints in ``UNREADABLE_MISPRINTS``); ``printed_wall`` the
        derived bulk with the wall terms as printed ((17) read by two rules; the reading called
        ``printed`` before the lattice study); ``paper_fit`` a calibration to figure 10's stated pair.
    radial_distribution : str
        chi(nu); the names of ``closures.RADIAL_DISTRIBUTIONS``.  Default (6) of the paper.
    concentration_gradient_flux : bool
        Keep the concentration-gradient term of the energy flux (11).  The paper drops it
        (§4); default False.
    overrides : tuple of (str, str)
        Switches set explicitly, overriding the reading (or, for ``FORM_SWITCHES``, the derived
        default).
    b_reading, b_length, g2_prefactor, wall_friction : str
        The resolved switches (read-only): the reading's value unless overridden.
        ``b_reading``: grouping of B in (17); ``b_length``: what multiplies B in (1 + B l),
        sigma/sigma_0 as in (16), (46) or d/sigma_0 as in (B15); ``g2_prefactor``:
        sigma_0/d (derived) or sigma_0/sigma (printed (46)); ``wall_friction``: 2 mu_w as
        in (15) or (pi/2) mu_w as in (B24).  ``MEANINGS`` spells out each value.
    f0_collision, f3_bracket, f3_coefficient, wall_energy_sign, shear_rate : str
        The printed forms that contradict the derivation but can be computed (read-only; each is
        its derived value unless the reading's ``forms`` set it, as ``printed`` does, or it is
        overridden):
        ``f0_collision``: "nu" (4 nu chi in F0, from (8)) or "mu" (4 mu chi, as (34) prints);
        ``f3_bracket``: "nu2_chi" (nu^2 chi in kappa's bracket, from (12)) or "nu_chi" (as (37));
        ``f3_coefficient``: "derived" (853/6000) or "printed" (0.1422 of (37));
        ``wall_energy_sign``: "derived" (the flux into the flow of (14)) or "printed" (the sign of
        (47), (50)); ``shear_rate``: "eq38" or "eq54" (the velocity by (54), F0 dropped).
    """

    reading: str
    radial_distribution: str
    concentration_gradient_flux: bool
    overrides: tuple

    def __init__(self, reading: str = DEFAULT_READING, radial_distribution: str = "ma_ahmadi",
                 concentration_gradient_flux: bool = False, overrides=(), *, b_reading=None,
                 b_length=None, g2_prefactor=None, wall_friction=None, f0_collision=None, f3_bracket=None,
                 f3_coefficient=None, wall_energy_sign=None, shear_rate=None):
        for name, value in (("reading", reading), ("radial_distribution", radial_distribution),
                            ("concentration_gradient_flux", concentration_gradient_flux)):
            MODEL_FIELDS[name].check(name, value)
        ov = dict(overrides)
        for name, value in (("b_reading", b_reading), ("b_length", b_length),
                            ("g2_prefactor", g2_prefactor), ("wall_friction", wall_friction),
                            ("f0_collision", f0_collision), ("f3_bracket", f3_bracket),
                            ("f3_coefficient", f3_coefficient), ("wall_energy_sign", wall_energy_sign),
                            ("shear_rate", shear_rate)):
            if value is not None:
                ov[name] = value
        every = {**SWITCHES, **FORM_SWITCHES}
        for name, value in ov.items():
            if name not in every:
                raise ValueError(f"overrides: {name!r} is not a switch; allowed: {', '.join(every)}")
            every[name].check(name, value)
        object.__setattr__(self, "reading", reading)
        object.__setattr__(self, "radial_distribution", radial_distribution)
        object.__setattr__(self, "concentration_gradient_flux", concentration_gradient_flux)
        object.__setattr__(self, "overrides", tuple((k, ov[k]) for k in every if k in ov))

    @classmethod
    def preset(cls, name: str, **changes) -> "ModelOptions":
        """The named reading (``READINGS``), with optional closure choices or switch overrides."""
        return cls(reading=name, **changes)

    def _switch(self, name):
        rd = READINGS[self.reading]
        default = rd.forms.get(name, FORM_DEFAULTS[name]) if name in FORM_SWITCHES else rd.switches[name]
        return dict(self.overrides).get(name, default)

    b_reading = property(lambda self: self._switch("b_reading"))
    b_length = property(lambda self: self._switch("b_length"))
    g2_prefactor = property(lambda self: self._switch("g2_prefactor"))
    wall_friction = property(lambda self: self._switch("wall_friction"))
    f0_collision = property(lambda self: self._switch("f0_collision"))
    f3_bracket = property(lambda self: self._switch("f3_bracket"))
    f3_coefficient = property(lambda self: self._switch("f3_coefficient"))
    wall_energy_sign = property(lambda self: self._switch("wall_energy_sign"))
    shear_rate = property(lambda self: self._switch("shear_rate"))

    @property
    def switches(self) -> dict:
        """The resolved switches of the reading, in the order of ``SWITCHES``."""
        return {k: self._switch(k) for k in SWITCHES}

    @property
    def forms(self) -> dict:
        """The resolved switches between derived and printed forms, in the order of ``FORM_SWITCHES``."""
        return {k: self._switch(k) for k in FORM_SWITCHES}

    def form_parameters(self) -> dict:
        """The parameters of the generated system the form switches set, by name (``f0_mu``, ...): the
        numbers of the generated index (0/1 selectors; ``q_sign`` is 1 or -1)."""
        return {FORM_PARAMETERS[k]: gen.FORM_SWITCHES[k][1][v] for k, v in self.forms.items()}

    @property
    def label(self) -> str:
        """The reading's name, with its overrides: ``derived`` or ``derived+b_reading=linear``."""
        return "+".join([self.reading] + [f"{k}={v}" for k, v in self.overrides])

    @property
    def variant(self) -> str:
        """The closures that run: the radial distribution, with ``_cgflux`` when the gradient flux is kept."""
        return self.radial_distribution + ("_cgflux" if self.concentration_gradient_flux else "")

    def record(self) -> dict:
        """What every output records: the reading, the resolved switches, the overrides, the closures."""
        return {"reading": self.reading, "label": self.label, **self.switches, **self.forms,
                "overrides": dict(self.overrides), "radial_distribution": self.radial_distribution,
                "concentration_gradient_flux": self.concentration_gradient_flux, "variant": self.variant}
