"""Standard JSON for every document the package writes or prints (`modal_tbi._json`): NaN and
infinities become null, numpy scalars and arrays plain numbers and lists.  Exact expectations."""

from __future__ import annotations

import json

import numpy as np

from modal_tbi import _json


def test_standard_json_has_no_nan():
    """Every written or printed document: NaN and infinities are null, numpy values plain."""
    doc = {"a": float("nan"), "b": np.float32(np.inf), "c": np.array([1.0, np.nan]), "d": (1,)}
    text = _json.dumps(doc)
    assert json.loads(text) == {"a": None, "b": None, "c": [1.0, None], "d": [1]}
    assert "NaN" not in text and "Infinity" not in text
