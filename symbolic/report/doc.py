"""The report as a document: blocks (headings, paragraphs, equations, checks, tables) and
their rendering to Markdown and to LaTeX; the check and erratum records; the results dict.

Text in blocks is Markdown-like: ``$...$`` is math (LaTeX), ```code``` spans become
``\\texttt`` in LaTeX (breakable at underscores and dots), ``**`` is dropped in LaTeX.
"""
from __future__ import annotations

import re
from dataclasses import dataclass


@dataclass
class Check:
    """One derived-vs-printed comparison, shown as derived, printed and a computed verdict."""

    eq: str
    title: str
    derived: str        # LaTeX (math)
    printed: str        # LaTeX (math)
    verdict: str        # text with $...$
    agrees: bool | None


@dataclass
class Erratum:
    """One row of the errata table."""

    key: str
    eq: str
    printed: str        # text with $...$
    derived: str        # text with $...$
    verdict: str        # computed, text with $...$
    resolution: str
    agrees: bool | None = False


def erratum_order(key: str):
    """Sort key of an erratum key: the rows 1-17 listed when the project started, in numeric order
    (16a-16e after 15, before 17), then the rows N1, N2, ... found while checking."""
    m = re.fullmatch(r"(N?)(\d+)([a-z]?)", key)
    if m is None:
        raise ValueError(f"erratum key {key!r} is not of the form 12, 16a or N3")
    return (m.group(1) == "N", int(m.group(2)), m.group(3))


class Results(dict):
    """What the sections computed, by check (``R["34"]``, ``R["B"]``, ...), and the errata rows.

    Each section adds its errata with :meth:`erratum` where it computes the check a row comes
    from; they collect, in the order computed, in ``R["errata"]``, which the errata section
    sorts (:func:`erratum_order`) and renders.
    """

    def erratum(self, key, eq, printed, derived, verdict, resolution, agrees=False) -> Erratum:
        rows = self.setdefault("errata", [])
        erratum_order(key)                       # validates the key
        if any(e.key == key for e in rows):
            raise ValueError(f"erratum {key!r} added twice")
        e = Erratum(key, eq, printed, derived, verdict, resolution, agrees)
        rows.append(e)
        return e


class Doc:
    """A list of blocks rendered to Markdown and to LaTeX."""

    def __init__(self):
        self.blocks = []

    def h(self, text, level=2):
        self.blocks.append(("h", level, text))

    def p(self, text):
        self.blocks.append(("p", text))

    def eq(self, latex):
        self.blocks.append(("eq", latex))

    def check(self, c: Check):
        self.blocks.append(("check", c))

    def table(self, headers, rows, widths=None):
        self.blocks.append(("table", headers, rows, widths))

    def pre(self, text):
        self.blocks.append(("pre", text))

    def checks(self) -> list:
        """Every check so far, in order."""
        return [b[1] for b in self.blocks if b[0] == "check"]


AGREES_MARK = {True: "agrees", False: "DISAGREES", None: "see verdict"}


# ---------------------------------------------------------------------------
# Markdown
# ---------------------------------------------------------------------------
def render_md(doc: Doc) -> str:
    lines = []
    for b in doc.blocks:
        kind = b[0]
        if kind == "h":
            lines += ["#" * b[1] + " " + b[2], ""]
        elif kind == "p":
            lines += [b[1], ""]
        elif kind == "eq":
            lines += ["$$", b[1], "$$", ""]
        elif kind == "pre":
            lines += ["```", b[1], "```", ""]
        elif kind == "check":
            c = b[1]
            lines += [f"**{c.eq} {c.title}** ({AGREES_MARK[c.agrees]})", "", "Derived:", "", "$$", c.derived, "$$",
                      "", "Printed:", "", "$$", c.printed, "$$", "", "Verdict: " + c.verdict, ""]
        elif kind == "table":
            headers, rows = b[1], b[2]

            def esc(s):
                return str(s).replace("|", r"\|").replace("\n", " ")
            lines.append("| " + " | ".join(esc(h) for h in headers) + " |")
            lines.append("|" + "|".join("---" for _ in headers) + "|")
            for row in rows:
                lines.append("| " + " | ".join(esc(c) for c in row) + " |")
            lines.append("")
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------------------
# LaTeX
# ---------------------------------------------------------------------------
_TEX_ESC = {"\\": r"\textbackslash{}", "#": r"\#", "%": r"\%", "&": r"\&", "_": r"\_", "{": r"\{",
            "}": r"\}", "~": r"\textasciitilde{}", "^": r"\textasciicircum{}", "§": r"\S{}",
            "<": r"\textless{}", ">": r"\textgreater{}", "|": r"\textbar{}"}


def _tex_plain(s):
    return "".join(_TEX_ESC.get(ch, ch) for ch in s)


def tex_text(s):
    """Text with $...$ math and `code` spans -> LaTeX (escape outside math).

    Code spans may break after ``_``, ``.`` and ``/``, plain text (at a cost) after ``_``, so that
    long identifiers wrap inside narrow table columns instead of running into the next one.
    """
    out = []
    for i, part in enumerate(s.split("$")):
        if i % 2 == 1:
            out.append("$" + part + "$")
        else:
            for j, seg in enumerate(part.split("`")):
                if j % 2 == 1:
                    tt = (_tex_plain(seg).replace(r"\_", r"\_\allowbreak{}").replace(".", r".\allowbreak{}")
                          .replace("/", r"/\allowbreak{}"))
                    out.append(r"\texttt{" + tt + "}")
                else:            # identifiers outside code spans may break at underscores, if they must
                    out.append(_tex_plain(seg).replace("**", "").replace(r"\_", r"\_\penalty500{}"))
    return "".join(out)


def _tex_display(latex):
    if len(latex) > 120:          # shrink (never enlarge) to the line width
        return ("\\[\n\\resizebox{\\ifdim\\width>\\linewidth\\linewidth\\else\\width\\fi}{!}{$\\displaystyle "
                + latex + "$}\n\\]")
    return "\\[\n" + latex + "\n\\]"


def _tex_rule(n: int) -> str:
    """A table rule with 2pt of space above and below it.  A page may break only right after the rule
    (``\\cline``, unlike longtable's ``\\hline``, is not drawn again at the top of the next page)."""
    return rf"\noalign{{\nobreak\vskip 2pt}}\cline{{1-{n}}}\noalign{{\nobreak\vskip 2pt}}"


def render_tex(doc: Doc, title: str) -> str:
    out = [r"\documentclass[10pt]{article}",
           r"\usepackage[T1]{fontenc}",
           r"\usepackage[utf8]{inputenc}",
           r"\usepackage{lmodern}",
           r"\usepackage[margin=2cm]{geometry}",
           r"\usepackage{amsmath,amssymb}",
           r"\usepackage{longtable,array}",
           r"\usepackage{graphicx}",
           r"\setlength{\parindent}{0pt}\setlength{\parskip}{4pt}",
           r"\setlength{\emergencystretch}{3em}",
           r"\allowdisplaybreaks",
           r"\title{" + tex_text(title) + "}", r"\date{}",
           r"\begin{document}", r"\maketitle"]
    for b in doc.blocks:
        kind = b[0]
        if kind == "h":
            if b[1] == 1:          # the document title, already set by \maketitle
                continue
            cmd = {2: "section", 3: "subsection", 4: "subsubsection"}[b[1]]
            out.append(f"\\{cmd}*{{{tex_text(b[2])}}}")
        elif kind == "p":
            out.append(tex_text(b[1]) + "\n")
        elif kind == "eq":
            out.append(_tex_display(b[1]))
        elif kind == "pre":
            out.append("\\begin{verbatim}\n" + b[1] + "\n\\end{verbatim}")
        elif kind == "check":
            c = b[1]
            out.append(f"\\paragraph{{{tex_text(c.eq + ' ' + c.title)} ({AGREES_MARK[c.agrees]})}}\\mbox{{}}\n")
            out.append("Derived:" + _tex_display(c.derived))
            out.append("Printed:" + _tex_display(c.printed))
            out.append("Verdict: " + tex_text(c.verdict) + "\n")
        elif kind == "table":
            headers, rows, widths = b[1], b[2], b[3]
            n = len(headers)
            widths = widths or [1.0 / n] * n
            scale = (0.985 - 0.0125 * n) / sum(widths)       # leave room for 2 x 3pt column separation
            widths = [round(w_ * scale, 4) for w_ in widths]
            spec = "".join(f">{{\\raggedright\\arraybackslash}}p{{{w}\\linewidth}}" for w in widths)
            # a gap on both sides of every rule and between the lines of a cell, so that inline
            # fractions neither touch a rule nor the line above or below them
            out.append("{\\footnotesize\\setlength{\\tabcolsep}{3pt}\\setlength{\\lineskiplimit}{1.5pt}"
                       "\\setlength{\\lineskip}{2pt}")
            out.append(f"\\begin{{longtable}}{{{spec}}}")
            out.append(_tex_rule(n))
            out.append(" & ".join(r"\textbf{" + tex_text(h) + "}" for h in headers) + r" \\" + _tex_rule(n))
            out.append(r"\endhead")
            for row in rows:
                out.append(" & ".join(tex_text(str(c)) for c in row) + r" \\" + _tex_rule(n))
            out.append(r"\end{longtable}}")
    out.append(r"\end{document}")
    return "\n".join(out) + "\n"
