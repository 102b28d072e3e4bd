"""§8 and §9 of the report: the errata table and the list of all checks.

The sections add the errata rows where they compute the checks the rows come from
(:meth:`Results.erratum`); here they are only sorted and rendered.
"""
from __future__ import annotations

from .doc import Doc, Results, erratum_order


def section_errata(doc: Doc, R: Results):
    doc.h("8. Errata table")
    doc.p("Every verdict below is assembled from the SymPy results computed in §§1-5 of this report when it runs. "
          "Rows 1-17 are the disagreements apparent on reading the paper, each verified here; rows N1-N10 are "
          "the further ones the checks of §§2-5 and the appendices found.")
    E = R.setdefault("errata", [])
    E.sort(key=lambda e: erratum_order(e.key))
    doc.table(["#", "equation", "printed", "derived", "computed verdict", "how the code resolves it"],
              [[e.key, e.eq, e.printed, e.derived, e.verdict, e.resolution] for e in E],
              [0.035, 0.08, 0.2, 0.255, 0.255, 0.175])


def section_summary(doc: Doc):
    doc.h("9. All checks")
    doc.table(["equation", "check", "verdict"],
              [[c.eq, c.title, {True: "agrees", False: "DISAGREES", None: "see text"}[c.agrees]]
               for c in doc.checks()],
              [0.2, 0.5, 0.2])
