"""The passes of a ruleset after its schema pass: the model build, then the semantic checks.

The build (:mod:`fuzzyengine.model.build`) resolves names and expands grids; only if it found
no error, the semantic pass (:mod:`.checks`) and the checks of the ruleset's sections listed in
:data:`fuzzyengine.config.kinds.SECTIONS` (learning, training, controllers, selector) run.
"""

from __future__ import annotations

from ..config.kinds import SECTIONS, resolve
from ..config.source import Document, Same, memoized
from ..errors import Diagnostic
from ..model.build import build_ruleset
from ..model.declarations import Ruleset
from .checks import check_ruleset


def ruleset_passes(document: Document) -> tuple[Ruleset, list[Diagnostic]]:
    """The built ruleset and every diagnostic of the passes, sorted by position (once per
    document in a :func:`~fuzzyengine.config.source.session`: ``validate`` checks a ruleset
    file, then loads it again as a reproduction's variant)."""
    ruleset, diagnostics = memoized(("ruleset passes", Same(document)),
                                    lambda: _passes(document))
    return ruleset, list(diagnostics)


def _passes(document: Document) -> tuple[Ruleset, tuple[Diagnostic, ...]]:
    ruleset, diagnostics = build_ruleset(document)
    if not any(d.severity == "error" for d in diagnostics):
        diagnostics += check_ruleset(ruleset) + _check_sections(document, ruleset)
    return ruleset, tuple(sorted(diagnostics, key=lambda d: (d.location.file, d.location.line,
                                                             d.location.column)))


def check_ruleset_document(document: Document) -> list[Diagnostic]:
    """Every diagnostic of the passes (the check of ``kind: ruleset``)."""
    return ruleset_passes(document)[1]


def _check_sections(document: Document, ruleset: Ruleset) -> list[Diagnostic]:
    """The problems of the sections the ruleset has (e.g. the ``learning`` section's behaviour
    and output names, seed tags, signal expressions)."""
    problems: list[Diagnostic] = []
    for section, check in SECTIONS.items():
        if section in document.data:
            problems += resolve(check)(document, ruleset)
    return problems
