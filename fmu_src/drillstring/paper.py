"""The paper's tables (transcribed in data/paper_tables.json, shipped with the package)."""

from __future__ import annotations

import json
from functools import lru_cache
from importlib import resources


@lru_cache(maxsize=1)
def tables() -> dict:
    with resources.files("drillstring").joinpath("data/paper_tables.json").open("r", encoding="utf-8") as f:
        return json.load(f)
