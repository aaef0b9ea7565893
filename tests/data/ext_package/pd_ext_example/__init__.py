"""A user's package with a compiled law of its own (gain_law.cpp), registered with parallel_dyn.native."""
from parallel_dyn import native

EXTENSION = native.register_extension(f"{__package__}._gain_law")


def gain_law(k: float, n: int):
    """The compiled law tau = k (qa_d - qa) on n actuators (a parallel_dyn.native Law)."""
    mod = EXTENSION.load()
    if mod is None:
        raise RuntimeError(EXTENSION.unavailable_reason())
    return mod.GainLaw(float(k), int(n))
