"""The SymPy checks and number formats every section uses.

``is_zero`` decides whether an expression vanishes (cancel, simplify, or sample points when
the expression is too large or simplification leaves a residue); ``compare`` turns the
comparison of a derived and a printed expression into a verdict text.  ``L`` is
``sympy.latex`` with the derivation's display names; ``fnum`` and ``ftxt`` format numbers.
The sample points are drawn from a seeded generator in a fixed order of the symbols, so
the report is the same on every run.
"""
from __future__ import annotations

import random

import sympy as sp
from sympy.printing.latex import LatexPrinter

from .. import constitutive as C
from .. import system as Sy
from .. import wall as Wl


def _display_map():
    return {C.DW: sp.Symbol("w'"), C.DU: sp.Symbol("u'"), C.DNU: sp.Symbol(r"\nu'"),
            Wl.s_hat: sp.Symbol(r"\hat{s}"), Wl.d_hat: sp.Symbol(r"\hat{d}"), Wl.tan_a: sp.Symbol(r"(\tan\alpha)"),
            Wl.u_w: sp.Symbol(r"\hat{u}_w"), sp.Symbol("N_hat", positive=True): sp.Symbol(r"\hat{N}"),
            sp.Symbol("N_pos", positive=True): sp.Symbol(r"\hat{N}"), Wl.fw: sp.Symbol("f_w"),
            Wl.L0: sp.Symbol("L_0"), Sy.cos_a: sp.Symbol(r"\cos\alpha"), Sy.g2a: sp.Symbol("g_{2a}"),
            Sy.g2b: sp.Symbol("g_{2b}"), Sy.N0: sp.Symbol(r"\hat{N}_0")}


def _terminating(q: int) -> bool:
    """True if 1/q has a finite decimal expansion (q has no prime factor but 2 and 5)."""
    for f in (2, 5):
        while q % f == 0:
            q //= f
    return q == 1


def exact_decimal(x) -> str | None:
    """The finite decimal expansion of a rational, e.g. 853/500000 -> '0.001706'; None if it has none."""
    x = sp.Rational(x)
    if not _terminating(int(x.q)):
        return None
    k = 0
    while (x * 10**k).q != 1:
        k += 1
    digits = str(abs(int(x * 10**k))).rjust(k + 1, "0")
    s = digits[:len(digits) - k] + ("." + digits[len(digits) - k:] if k else "")
    return ("-" if x < 0 else "") + s


def _long(x) -> bool:
    """A rational worth printing as a decimal: a denominator of 20 or more, or a numerator of 100 or more."""
    return x.q >= 20 or (x.q > 1 and abs(x.p) >= 100)


def _sig(dec: str) -> int:
    """The number of significant digits of a decimal string."""
    return len(dec.lstrip("-").replace(".", "").lstrip("0"))


def _as_decimal(x) -> str | None:
    """A long positive rational as its exact decimal (853/500000 -> '0.001706'), if it has a short one;
    with a denominator of 1000 or more, also one whose decimal repeats a single digit."""
    if x.is_Integer or not _long(x):
        return None
    if x < sp.Rational(1, 1000):
        return None
    dec = exact_decimal(x)
    if dec is None and x.q >= 1000:             # one repeating digit: 853/300000 -> 0.00284\overline{3}
        dec = frep(x, max_period=1)
        dec = None if dec.startswith("\\") else dec
    if dec is None or _sig(dec.split("\\")[0]) > 7:
        return None
    return dec


class _DecimalLatex(LatexPrinter):
    """sympy.latex, except that long rationals with a short exact decimal print as that decimal:
    853/500000 -> 0.001706, 303/25 -> 12.12, chi^(339/500) -> chi^{0.678}; a coefficient whose
    reciprocal is such a decimal goes to the denominator (500000/853 x -> x/(0.001706)).  Other
    rationals stay fractions (1/3, 3125/20472), except one with a denominator of 1000 or more whose
    decimal repeats one digit (853/6000 -> 0.1421\\overline{6}), exact too."""

    def _print_Rational(self, expr):
        dec = _as_decimal(abs(expr))
        if dec is None:
            return super()._print_Rational(expr)
        return ("-" if expr < 0 else "") + dec

    def _print_Mul(self, expr):
        c, rest = expr.as_coeff_Mul()
        if c.is_Rational and not c.is_Integer and rest != 1:
            if c < 0 and (_as_decimal(-c) or _as_decimal(1 / -c)):
                return "- " + self._print(-expr)
            num, den = sp.fraction(rest, exact=True)
            top = "" if num == 1 else self._print(num)
            top = r"\left(" + top + r"\right)" if num.is_Add else top
            bottom = "" if den == 1 else self._print(den)
            dec = _as_decimal(c)
            if dec is not None:
                top = dec + (r"\," + top if top else "")          # 0.001706\,u' w: the number set apart
                return top if den == 1 else r"\frac{%s}{%s}" % (top, bottom)
            inv = _as_decimal(1 / c) if c > 100 else None       # 500000/853, not 192/5
            if inv is not None and _sig(inv) <= 4:
                return r"\frac{%s}{%s}" % (top or "1", (inv + " " + bottom).strip())
        return super()._print_Mul(expr)


def L(e, decimals=True, **settings):
    """sympy.latex with the display names of the derivation's symbols (s_hat -> \\hat s, ...).

    With ``decimals``, long rationals with a finite decimal expansion print as that decimal (exact:
    853/500000 as 0.001706); the others (853/6000) stay fractions.  ``settings`` go to the LaTeX
    printer.
    """
    try:
        e = sp.sympify(e)
        if isinstance(e, sp.Basic):
            e = e.xreplace(_display_map())
    except (sp.SympifyError, TypeError):
        pass
    return _DecimalLatex(settings).doprint(e) if decimals else sp.latex(e, **settings)


# ---------------------------------------------------------------------------
# Numbers and words for the text
# ---------------------------------------------------------------------------
def fnum(x, digits=4):
    """A number for the text, e.g. 0.1422 or 2.34e-04."""
    x = float(x)
    if x == 0:
        return "0"
    if 1e-3 <= abs(x) < 1e5:
        return f"{x:.{digits}g}"
    m, e = f"{x:.{digits - 1}e}".split("e")
    return rf"{m}\times 10^{{{int(e)}}}"


def frep(x, max_period=3) -> str:
    """A rational as an exact decimal, its repeating part overlined (853/6000 -> 0.1421\\overline{6});
    a rational whose period is longer than max_period, as a fraction."""
    x = sp.Rational(x)
    dec = exact_decimal(abs(x))
    sign = "-" if x < 0 else ""
    if dec is not None:
        return sign + dec
    p, q = abs(int(x.p)), int(x.q)
    whole, rem = divmod(p, q)
    digits, seen = [], {}
    while rem and rem not in seen:
        seen[rem] = len(digits)
        rem *= 10
        digits.append(str(rem // q))
        rem %= q
    start = seen[rem]
    if len(digits) - start > max_period:
        return sign + rf"\frac{{{p}}}{{{q}}}"
    return sign + f"{whole}." + "".join(digits[:start]) + r"\overline{" + "".join(digits[start:]) + "}"


def ftxt(x, digits=4):
    """fnum for running text: wrapped in $...$ when it needs an exponent."""
    s = fnum(x, digits)
    return f"${s}$" if "times" in s else s


def tf(b):
    """'yes' or 'no'."""
    return "yes" if b else "no"


def sign_word(sgn):
    """The sign of a SymPy sign() result as a word."""
    return {1: "positive", -1: "negative", 0: "zero"}.get(int(sgn), str(sgn))


# ---------------------------------------------------------------------------
# Deciding zero, comparing derived with printed
# ---------------------------------------------------------------------------
_SAMPLE_RANGES = {"theta": (0.2, 1.35), "r": (0.5, 0.95), "r_w": (0.5, 0.95), "mu": (0.0, 0.5),
                  "mu_w": (0.0, 0.5), "nu": (0.05, 0.6), "alpha": (0.1, 1.0)}


def _sample_point(expr, rng):
    pt = {}
    for s in sorted(expr.free_symbols, key=sp.default_sort_key):    # a fixed order: same points every run
        lo, hi = _SAMPLE_RANGES.get(s.name, (0.2, 2.0))
        pt[s] = sp.Float(rng.uniform(lo, hi), 30)
    return pt


def numeric_zero(expr, n=5, tol=1e-20, seed=1):
    """True if expr vanishes (to tol) at n random points of its free symbols."""
    rng = random.Random(seed)
    expr = sp.sympify(expr)
    for _ in range(n):
        v = sp.N(expr.subs(_sample_point(expr, rng)), 30)
        if not v.is_number or abs(complex(v)) > tol:
            return False
    return True


def is_zero(expr, max_ops=250):
    """(zero?, how decided): cancel, then simplify, for expressions up to max_ops operations; sample points
    for larger ones (and whenever the symbolic attempt leaves a residue)."""
    expr = sp.sympify(expr)
    if expr == 0:
        return True, "identically"
    if sp.count_ops(expr) <= max_ops:
        try:
            if sp.cancel(sp.together(sp.powsimp(expr))) == 0:
                return True, "cancel"
        except (sp.PolynomialError, TypeError):
            pass
        s = sp.simplify(expr)
        if s == 0:
            return True, "simplify"
        if sp.simplify(sp.expand_trig(s)) == 0:
            return True, "simplify"
    if numeric_zero(expr):
        return True, "numerically at 5 sample points (|residual| < 1e-20)"
    return False, "simplify and sample points"


def compare(derived, printed):
    """Verdict text and agreement flag for two expressions that should be equal."""
    ok, how = is_zero(derived - printed)
    if ok:
        return True, rf"equal: derived $-$ printed $= 0$ (shown {how if how == 'identically' else 'by ' + how})"
    diff = sp.factor(sp.simplify(printed - derived))
    ratio = sp.simplify(printed / derived)
    if ratio.is_number:
        return False, (rf"differ: printed/derived $= {L(ratio)}$"
                       + (rf" $\approx {fnum(ratio)}$" if not ratio.is_Rational else ""))
    return False, rf"differ: printed $-$ derived $= {L(diff)}$"


def primes(e):
    """Kept for readability at call sites: L() already shows w', u', nu'."""
    return sp.sympify(e)


def is_const(e, syms):
    """True if e contains none of syms."""
    return not (sp.sympify(e).free_symbols & set(syms))


# ---------------------------------------------------------------------------
# Limits in nu, and the group xi = (1 + r)(1 - r + 2 mu)
# ---------------------------------------------------------------------------
XI = sp.Symbol("xi", positive=True)     # xi = (1 + r)(1 - r + 2 mu), the inelastic-frictional group


def xi_form(e):
    """Write an expression in r, mu through xi = (1 + r)(1 - r + 2 mu) where mu enters only that way."""
    r, mu = C.r, C.mu
    e2 = sp.factor(sp.simplify(sp.sympify(e).subs(mu, (XI / (1 + r) - 1 + r) / 2)))
    return e2 if not e2.has(mu) else e


def _lowest_term(e, x):
    P_ = sp.Poly(sp.expand(e), x)
    k = min(m[0] for m, _ in P_.terms())
    return k, P_.coeff_monomial(x**k)


def limit_nu0(F):
    """Leading term of F as nu -> 0 with chi = 1 + O(nu): (power p, coefficient c), F ~ c nu^p."""
    num, den = sp.fraction(sp.together(F.subs(C.chi, 1)))
    kn, cn = _lowest_term(num, C.nu)
    kd, cd = _lowest_term(den, C.nu)
    return kn - kd, sp.factor(cn / cd)
