"""The former name of `parallel_dyn.legs` (leg-space kinematics and statics of a platform on legs), kept
so that code importing that name runs unchanged."""
from .legs import inverse_jacobian, leg_forces, leg_lengths, leg_vectors  # noqa: F401
