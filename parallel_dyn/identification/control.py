"""A controller's model from dynamic parameters, identified or not: the actuated dynamics
tau_a = M(qa) aa + c(qa, va) + g(qa) of a closed chain through the identification regressor, so that the base
parameters alone define it (with the rotor inertias, friction and offsets the estimate holds)."""
from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..errors import ClosureError
from ..validate import vector
from .model import IdentificationModel, TrajectoryStates


class ParameterModel:
    """The `controllers.base` NominalModel of parameters `theta` of an `IdentificationModel`: theta (n,) over
    model.names, or the values of `columns` only (e.g. identified base parameters theta_b with
    columns = basis.index: tau = Y_b theta_b on every closure-consistent motion).

    At an actuated state (qa [rad or m], va [rad/s or m/s]) the closure is solved from the previous two calls'
    configurations extrapolated (a control loop calls it once a period) and the model is read off the regressor at n_act + 2 closure-consistent motions of that
    configuration: g = tau(v = 0, a = 0) (gravity, springs, offsets), c = tau(v, a0) - g (a0: the
    acceleration for aa = 0; Coriolis, friction, dampers), M e_i = tau(0, G e_i) - g (rotor inertias on
    the diagonal)."""

    def __init__(self, model: IdentificationModel, theta, columns=None):
        self.model = model
        self.columns = np.arange(model.n) if columns is None else np.asarray(columns, int)
        self.theta = vector(theta, self.columns.size, "theta")
        self._q = ()  # the last two configurations: the next call's Newton start extrapolated from them

    def _efforts(self, states: TrajectoryStates) -> np.ndarray:
        W, known = self.model.observation(states, self.columns)
        return (W @ self.theta + known).reshape(len(states.q), -1)

    def dynamics(self, qa, va):
        """(M (n_act, n_act), c (n_act,), g (n_act,)) at the actuated state (qa, va)."""
        m = self.model
        r = m.robot
        na = r.n_act
        qa, va = vector(qa, na, "qa"), vector(va, na, "va")
        guess = None
        if len(self._q) == 2:  # (a control loop's calls come at one period: a linear extrapolation)
            guess = pin.integrate(r.model, self._q[1], pin.difference(r.model, *self._q))
        elif self._q:
            guess = self._q[0]
        try:
            st = m.states(qa, va, np.zeros(na), q_guess=guess, warm=guess is not None)
        except ClosureError:  # far from the last calls (a new run): from the model's last assembly
            st = m.states(qa, va, np.zeros(na))
        q = st.q[0]
        self._q = (self._q[-1], q) if self._q else (q,)
        G = st.G[0]
        n = na + 2
        V, A = np.zeros((n, r.nv)), np.zeros((n, r.nv))
        V[1], A[1] = st.v[0], st.a[0]
        A[2:] = G.T
        tau = self._efforts(TrajectoryStates(np.repeat(q[None], n, 0), V, A, np.repeat(G[None], n, 0)))
        g = tau[0]
        return (tau[2:] - g).T, tau[1] - g, g

    def inverse_dynamics(self, qa, va, aa):
        M, c, g = self.dynamics(qa, va)
        return M @ vector(aa, self.model.robot.n_act, "aa") + c + g

    def along(self, qa, va, aa, every: int = 1) -> np.ndarray:
        """tau_a (N, n_act) along actuated samples (N, n_act), all at once (a feed-forward, `nominal.feedforward`
        of this model). every > 1: the rigid-body part at one sample in `every` (and the last), linearly
        interpolated between (a reference's inverse dynamics is smooth over a few control periods: at 1 ms
        along a 0.2 s quintic move the interpolation error is ~1e-5 of the effort), the rotor, friction and
        offset terms at every sample (the Coulomb term steps at a reversal)."""
        m = self.model
        qa, va, aa = (np.atleast_2d(np.asarray(x, float)) for x in (qa, va, aa))
        if every <= 1:
            return self._efforts(m.states(qa, va, aa))
        N = len(qa)
        k = np.unique(np.r_[np.arange(0, N, int(every)), N - 1])
        rigid = self.columns < m.n_tree
        W, known = m.observation(m.states(qa[k], va[k], aa[k]), self.columns[rigid])
        at_k = (W @ self.theta[rigid] + known).reshape(len(k), -1)
        tau = np.column_stack([np.interp(np.arange(N), k, at_k[:, i]) for i in range(at_k.shape[1])])
        A = m.actuator_columns(va, aa, self.columns[~rigid])
        return tau + A @ self.theta[~rigid]
