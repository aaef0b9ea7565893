"""Robot parameter files: a robot folder's params.yaml, each entry {value, unit, source[, placeholder]}."""
from __future__ import annotations

import copy
import functools
from pathlib import Path

import numpy as np
import yaml

from .errors import DescriptionError

KNOWN_UNITS = {"1", "m", "kg", "kg*m^2", "rad", "deg", "s", "m/s", "rad/s", "m/s^2", "N", "N*m", "m/rev",
               "N*s/m", "N*m*s/rad", "N/m"}


_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  # libyaml's parser when PyYAML has it: same documents


@functools.lru_cache(maxsize=256)
def _parsed(text: str):
    """The parsed YAML document `text`: a robot's files are parsed once per process (a study run loads
    its robot, hence its params, every time); keyed by the text itself, so an edit is always seen."""
    return yaml.load(text, Loader=_LOADER)


def read_yaml_mapping(path, what: str) -> dict:
    """The YAML mapping in file `path` (empty file: {}); DescriptionError naming the file otherwise."""
    try:
        raw = copy.deepcopy(_parsed(Path(path).read_text())) or {}
    except yaml.YAMLError as e:
        raise DescriptionError(f"{path}: not valid YAML: {e}") from None
    if not isinstance(raw, dict):
        raise DescriptionError(f"{path}: expected a mapping of {what}")
    return raw


def read_params(path, with_meta: bool = False) -> dict:
    """{key: value} (floats or numpy arrays, SI) of the params.yaml at `path`; with_meta=True gives the
    full entries {key: {value, unit, source, placeholder}} (`registry.load_params` reads a robot's by name)."""
    raw = read_yaml_mapping(path, "parameter names to entries")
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
