"""Shared test setup: make the repository root importable (``symbolic`` is not installed
as a package by every install mode) and provide the fixed random generator."""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

#: one seed for every randomised test, so failures reproduce
SEED = 19960601


@pytest.fixture
def rng():
    return np.random.default_rng(SEED)


def readme_scene() -> str:
    """The scene file shown in README.md (its first ```toml block), so tests check the docs."""
    text = (ROOT / "README.md").read_text()
    start = text.index("```toml\n") + len("```toml\n")
    return text[start:text.index("```", start)]
