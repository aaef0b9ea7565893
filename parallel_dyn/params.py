"""Robot parameter files: models/<name>/params.yaml, each entry {value, unit, source[, placeholder]}."""
from __future__ import annotations

import numpy as np
import yaml

from .errors import DescriptionError, UnknownNameError
from .robot import MODELS_DIR, normalize_name

KNOWN_UNITS = {"1", "m", "kg", "kg*m^2", "rad", "deg", "s", "m/s", "rad/s", "m/s^2", "N", "N*m", "m/rev",
               "N*s/m", "N*m*s/rad"}


def load_params(name: str, with_meta: bool = False) -> dict:
    """{key: value} (floats or numpy arrays, SI) of a robot's parameter file.

    with_meta=True returns the full entries {key: {value, unit, source, placeholder}}.
    """
    path = _params_path(normalize_name(name))
    try:
        raw = yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError as e:
        raise DescriptionError(f"{path}: not valid YAML: {e}") from None
    if not isinstance(raw, dict):
        raise DescriptionError(f"{path}: expected a mapping of parameter names to entries")
    out = {}
    for key, entry in raw.items():
        if not isinstance(entry, dict) or "value" not in entry or "unit" not in entry:
            raise DescriptionError(f"{path}: entry {key!r} must be a mapping with 'value' and 'unit'")
        if entry["unit"] not in KNOWN_UNITS:
            raise DescriptionError(f"{path}: entry {key!r}: unknown unit {entry['unit']!r} "
                                   f"(known: {sorted(KNOWN_UNITS)})")
        v = entry["value"]
        if with_meta:
            out[key] = entry
        elif isinstance(v, str):  # a name (e.g. the nominal model of a plant), unit "1"
            out[key] = v
        else:
            try:
                if isinstance(v, bool):
                    raise TypeError
                out[key] = np.asarray(v, float) if isinstance(v, list) else float(v)
            except (TypeError, ValueError):
                raise DescriptionError(f"{path}: entry {key!r}: value {v!r} is not a number or a list of numbers") from None
    return out


def _params_path(name: str):
    """models/<name>/params.yaml, or the base model's file for a variant listed in a variants.yaml."""
    path = MODELS_DIR / name / "params.yaml"
    if path.is_file():
        return path
    for variants in MODELS_DIR.glob("*/variants.yaml"):
        if name in (yaml.safe_load(variants.read_text()) or {}):
            return variants.parent / "params.yaml"
    raise UnknownNameError(f"no parameter file for robot {name!r} ({path})")
