"""Measured runs and their processing for identification: positions (encoder readings) and torques,
zero-phase low-pass filtering, derivatives, decimation (Gautier's IDIM data chain).

A `Recording` holds what a real robot logs: the measured actuated positions qa (N, n_act) [rad or m] and the
actuator efforts tau (N, n_act) [N m or N] at instants t (N,) [s] of one sampling period. A commanded
effort held over the period (zero-order hold, as every digital controller and the simulator apply it)
acts, over the band of the motion, as the effort at mid-period: `process` therefore pairs tau_k with the
state at t_k + dt / 2 (`zoh=True`), from the filtered positions by 4th-order midpoint stencils.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError, LogFileError
from ..simulation.log import load_log


@dataclass
class Recording:
    """One run: t (N,) [s], evenly sampled; qa (N, n_act) measured actuated positions; tau (N, n_act)
    measured (or commanded) efforts; name: where it came from."""

    t: np.ndarray
    qa: np.ndarray
    tau: np.ndarray
    name: str = "run"

    @property
    def dt(self) -> float:
        return float(self.t[1] - self.t[0])

    def check(self, n_act: int):
        N = len(self.t)
        if N < 16:
            raise InputError(f"{self.name}: {N} samples; identification needs a longer run")
        for what, x in (("qa", self.qa), ("tau", self.tau)):
            if np.shape(x) != (N, n_act) or not np.isfinite(x).all():
                raise InputError(f"{self.name}: {what} must be finite of shape ({N}, {n_act}), got {np.shape(x)}")
        d = np.diff(self.t)
        if not np.allclose(d, d[0], rtol=1e-6, atol=1e-12) or d[0] <= 0:
            raise InputError(f"{self.name}: the samples must be evenly spaced in time")


def from_log(log, name: str = "log", every: int = 1) -> Recording:
    """The measurements of a simulation log: the encoder readings `qa_meas` and the measured effort
    `tau_meas` (`with_torque_noise`), else the applied effort `tau`. every: one sample in this many logged
    periods, with the efforts averaged over the `every` periods from it (a logger's anti-aliasing: a drive
    reports its mean current over the log period, which is what the held-effort pairing of `process`
    models), the positions read at its start."""
    s = log.signals
    tau = np.asarray(s["tau_meas"] if "tau_meas" in s else s["tau"], float)
    t, qa = np.asarray(log.t, float), np.asarray(s["qa_meas"], float)
    every = int(every)
    if every < 1:
        raise InputError(f"from_log: every must be >= 1 logged periods, got {every}")
    if every > 1:
        n = len(t) // every
        t, qa, tau = t[:n * every:every], qa[:n * every:every], tau[:n * every].reshape(n, every, -1).mean(axis=1)
    return Recording(t, qa, tau, name)


def read(path) -> Recording:
    """A recording from an npz file: a `SimulationLog` (simulation.load_log) or a plain archive of a real
    robot's run with arrays t, qa, tau."""
    path = Path(path)
    if not path.is_file():
        raise LogFileError(f"{path}: no such log file")
    try:
        with np.load(path, allow_pickle=False) as z:
            if "metadata" not in z.files and {"t", "qa", "tau"} <= set(z.files):
                return Recording(z["t"], z["qa"], z["tau"], path.name)
    except (ValueError, OSError):
        pass
    return from_log(load_log(path), path.name)


def with_torque_noise(log, sigma, seed: int = 0):
    """Add `tau_meas` = tau + N(0, sigma^2) to a log's signals (sigma [N m or N], a scalar or (n_act,)):
    a torque sensor's (or a current measurement's) noise, in the logged measurement only, never in the
    effort the plant received. Seeded; the metadata records sigma and the seed. Returns the log."""
    tau = np.asarray(log.signals["tau"], float)
    log.signals["tau_meas"] = tau + torque_noise(tau.shape, sigma, seed)
    log.metadata["torque_noise"] = {"sigma": np.broadcast_to(np.asarray(sigma, float), tau.shape[1:]).tolist(),
                                    "seed": seed}
    return log


def torque_noise(shape, sigma, seed: int = 0) -> np.ndarray:
    """Seeded N(0, sigma^2) noise of `shape` (N, n_act); sigma [N m or N] a scalar or (n_act,), >= 0."""
    sigma = np.broadcast_to(np.asarray(sigma, float), shape[1:])
    if not (np.isfinite(sigma).all() and (sigma >= 0).all()):
        raise InputError(f"torque noise must be finite and >= 0, got {sigma.tolist()}")
    return np.random.default_rng([seed, 25]).normal(size=shape) * sigma


@dataclass
class Processing:
    """The data chain. cutoff_hz: the zero-phase Butterworth low-pass (order `order`, applied forward and
    backward) of positions and efforts alike; None: a twentieth of the sampling rate, and at least 5 x the
    motion's bandwidth (`bandwidth`): a closed loop moves the robot at its own bandwidth too, beyond the
    reference's (a 6-UPS platform under computed torque at 1 kHz: 10 Hz leaves 4 % of the effort
    unexplained, 60 Hz 0.2 %). decimate: keep one sample in this many after filtering; None: the rate
    brought to about 4 x the cutoff. trim [s]: dropped at both ends (filter transients); None: 5 / cutoff.
    zoh: the efforts are held over the sample period (module doc). min_speed: the rows of a joint whose
    speed is below this fraction of its peak speed are left out (at velocity reversals friction is
    not a function of the filtered velocity: stiction, dither)."""

    cutoff_hz: float | None = None
    order: int = 4
    decimate: int | None = None
    trim: float | None = None
    zoh: bool = True
    min_speed: float = 0.02


def bandwidth(t, x, energy: float = 0.9999) -> float:
    """The frequency [Hz] below which `energy` of the variance of the signals x (N, n) lies. The spectrum
    is of the Hann-windowed signals: a run's ends do not meet, and unwindowed their step leaks a 1/f^2 tail
    that put 1e-4 of the energy of a 0.4 Hz multisine beyond 280 Hz (the cutoff then sat at its 0.4 fs cap)."""
    from scipy import signal  # scipy: 0.3-0.6 s to import, only the identification needs it
    w = signal.get_window("hann", len(t))[:, None]
    X = np.abs(np.fft.rfft(signal.detrend(np.asarray(x, float), axis=0) * w, axis=0)) ** 2
    f = np.fft.rfftfreq(len(t), float(t[1] - t[0]))
    c = np.cumsum(X.sum(axis=1))
    return float(f[min(np.searchsorted(c, energy * c[-1]), len(f) - 1)])


def noise_correlation(sos, decimate: int, fs: float, cutoff_hz: float) -> float:
    """kappa = sum over lags l of rho(l r): white noise filtered by the zero-phase low-pass `sos` and kept one
    sample in r = decimate is correlated from sample to sample; the information of N such samples is that of
    N / kappa independent ones (for a regressor that varies slowly over the filter's memory, as a motion
    below the cutoff does). rho: the autocorrelation of the forward-backward filter's impulse response."""
    from scipy import signal  # scipy: 0.3-0.6 s to import, only the identification needs it
    n = int(np.ceil(40.0 * fs / cutoff_hz)) | 1
    delta = np.zeros(n)
    delta[n // 2] = 1.0
    h = signal.sosfiltfilt(sos, delta, padlen=0)
    rho = np.correlate(h, h, "full")[n - 1:] / (h @ h)  # lags 0 .. n-1
    return float(rho[0] + 2.0 * rho[decimate::decimate].sum())


@dataclass
class Processed:
    """Filtered, differentiated and decimated samples: t (M,) [s] (mid-period instants when zoh), qa, va,
    aa (M, n_act); tau (M, n_act) the filtered efforts, tau_raw the measured ones at the same samples;
    cutoff_hz, decimate, dt as used. coulomb: sign(va) (or its smoothed form) at the full rate, filtered
    by the same low-pass and decimated (Gautier's parallel filtering: the efforts' steps at velocity
    reversals are filtered alike in the regressor column that explains them). kappa: white noise's
    variance inflation over these samples (`noise_correlation`): each carries 1 / kappa of an independent one."""

    t: np.ndarray
    qa: np.ndarray
    va: np.ndarray
    aa: np.ndarray
    tau: np.ndarray
    tau_raw: np.ndarray
    cutoff_hz: float
    decimate: int
    dt: float
    coulomb: np.ndarray | None = None  # (M, n_act): the Coulomb column, filtered like the efforts (`process`)
    kappa: float = 1.0  # the filtered noise's correlation from sample to sample (`noise_correlation`)


# 4th-order stencils at the midpoint t_k + h/2 of samples k-2 .. k+3 (position and velocity use k-1 .. k+2)
_MID_Q = np.array([0.0, -1.0, 9.0, 9.0, -1.0, 0.0]) / 16.0
_MID_V = np.array([0.0, 1.0, -27.0, 27.0, -1.0, 0.0]) / 24.0
_MID_A = np.array([-5.0, 39.0, -34.0, -34.0, 39.0, -5.0]) / 48.0
# and at the sample t_k itself (samples k-2 .. k+2)
_AT_V = np.array([1.0, -8.0, 0.0, 8.0, -1.0]) / 12.0
_AT_A = np.array([-1.0, 16.0, -30.0, 16.0, -1.0]) / 12.0


def _stencil(x, c, k):
    """sum_i c_i x[k - 2 + i] for the sample indices k (M,)."""
    return sum(ci * x[k - 2 + i] for i, ci in enumerate(c) if ci != 0.0)


def process(rec: Recording, p: Processing = Processing(), coulomb=None) -> Processed:
    """Filter (zero-phase), differentiate (4th-order central stencils) and decimate one recording.
    coulomb: va -> the Coulomb regressor column (e.g. np.sign), evaluated at every sample of the filtered
    velocity and filtered like the efforts (None: not computed)."""
    from scipy import signal  # scipy: 0.3-0.6 s to import, only the identification needs it
    t, qa, tau, h = np.asarray(rec.t, float), np.asarray(rec.qa, float), np.asarray(rec.tau, float), rec.dt
    fs = 1.0 / h
    fc = p.cutoff_hz if p.cutoff_hz is not None else min(max(fs / 20.0, 5.0 * bandwidth(t, qa)), 0.4 * fs)
    if not (0 < fc < 0.5 * fs):
        raise InputError(f"{rec.name}: cutoff {fc:g} Hz must be in (0, {0.5 * fs:g}) Hz (the Nyquist frequency)")
    r = p.decimate if p.decimate is not None else max(1, int(fs / (4.0 * fc)))
    trim = p.trim if p.trim is not None else 5.0 / fc
    sos = signal.butter(p.order, fc, fs=fs, output="sos")
    pad = min(len(t) - 1, int(np.ceil(5.0 * fs / fc)))  # odd extension over 5 / fc: the edge transient decays in it
    qf = signal.sosfiltfilt(sos, qa, axis=0, padlen=pad)
    tf = signal.sosfiltfilt(sos, tau, axis=0, padlen=pad)
    n_trim = max(3, int(np.ceil(trim * fs)))
    k = np.arange(n_trim, len(t) - n_trim, r)
    if k.size < 4:
        raise InputError(f"{rec.name}: {len(t)} samples leave {k.size} after trimming {trim:g} s at each end "
                         f"and keeping one in {r}: record longer or lower the trim")
    stencils = (_MID_Q, _MID_V, _MID_A) if p.zoh else (None, _AT_V, _AT_A)
    q = _stencil(qf, stencils[0], k) if p.zoh else qf[k]
    v, a = _stencil(qf, stencils[1], k) / h, _stencil(qf, stencils[2], k) / h**2
    fc_col = None
    if coulomb is not None:
        every = np.arange(2, len(t) - 3)
        col = np.zeros_like(qf)
        col[every] = coulomb(_stencil(qf, stencils[1], every) / h)
        col[:2], col[-3:] = col[2], col[-4]
        fc_col = signal.sosfiltfilt(sos, col, axis=0, padlen=pad)[k]
    return Processed(t[k] + h / 2 if p.zoh else t[k], q, v, a, tf[k], tau[k], float(fc), int(r), h, fc_col,
                     noise_correlation(sos, r, fs, fc))
