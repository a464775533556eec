"""A detector of sustained oscillation in a run: where the stage speed swings, how much and how fast.

The signal is the cylinder's extension speed (the innermost stage's ``vN`` [m/s]). Its slow
part (the commanded motion, the stage changes) is removed by a zero-phase Butterworth high-pass
at :attr:`OscillationSettings.highpass` (``scipy.signal.sosfiltfilt``). In sliding windows of
:attr:`OscillationSettings.window`, every :attr:`OscillationSettings.step`, a window *oscillates* when

* its peak-to-peak swing exceeds twice :attr:`OscillationSettings.amplitude` (the amplitude is
  half the peak-to-peak, the ``+-`` of ``+-33 mm/s``), and
* its spectrum (``scipy.signal.periodogram``, Hann window) has one dominant frequency: at least
  :attr:`OscillationSettings.concentration` of the power between the high-pass and 50 Hz lies
  within 20 % of the peak's frequency (a stop's impact or a stage change is broadband), and
* the window holds at least :attr:`OscillationSettings.cycles` periods of that frequency, and
* the swing does not die out: its second half swings at least :attr:`OscillationSettings.persistence`
  times as much as its first (the ringing after a stage change or an impact decays).

Consecutive oscillating windows of one phase (raising ``u > 0``, lowering ``u < 0``) lasting at
least :attr:`OscillationSettings.min_duration` make one interval: its times and beam angles, its
largest amplitude and its median frequency. All values SI.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class OscillationSettings:
    """Thresholds of the oscillation detector (one set for every run).

    Attributes
    ----------
    window : float
        Length of a window [s]. Chosen: 2 s, five periods of a 2.5 Hz mode.
    step : float
        Spacing of the windows [s]. Chosen: 0.5 s.
    highpass : float
        Corner of the high-pass that removes the commanded motion [Hz]. Chosen: 0.3 Hz, the bottom of
        the stability band (:data:`dathc.simulation.stability.BAND`).
    amplitude : float
        Smallest amplitude (half peak-to-peak) that counts [m/s]. Chosen: 2 mm/s, a few per cent of a
        commanded speed and well above the ripple of a steady run.
    concentration : float
        Share of the window's power within 20 % of the dominant frequency [-]. Chosen: 0.5.
    cycles : float
        Fewest periods in a window [-]. Chosen: 3.
    persistence : float
        Least ratio of the second half's peak-to-peak to the first half's in a window [-]. Chosen: 0.7,
        a decay rate of 0.36/s (damping ratio 0.011 at 5 Hz) still counts as sustained.
    min_duration : float
        Shortest interval that counts as sustained [s]. Chosen: 3 s.
    """

    window: float = 2.0
    step: float = 0.5
    highpass: float = 0.3
    amplitude: float = 2e-3
    concentration: float = 0.5
    cycles: float = 3.0
    persistence: float = 0.7
    min_duration: float = 3.0


@dataclass(frozen=True)
class Oscillation:
    """One interval of sustained oscillation.

    Attributes
    ----------
    phase : str
        ``"raising"`` or ``"lowering"``.
    t_start, t_end : float
        The interval [s].
    phi_start, phi_end : float
        Beam angles at its ends [rad].
    amplitude : float
        Largest half peak-to-peak of the speed in its windows [m/s].
    frequency : float
        Median dominant frequency of its windows [Hz].
    """

    phase: str
    t_start: float
    t_end: float
    phi_start: float
    phi_end: float
    amplitude: float
    frequency: float

    def to_dict(self) -> dict[str, float | str]:
        """The summary's form (the attribute names as keys)."""
        return {
            "phase": self.phase,
            "t_start": self.t_start,
            "t_end": self.t_end,
            "phi_start": self.phi_start,
            "phi_end": self.phi_end,
            "amplitude": self.amplitude,
            "frequency": self.frequency,
        }


def hann(n: int) -> NDArray[np.float64]:
    """The periodic Hann window of ``n`` samples (for spectra; scipy.signal's ``get_window("hann", n)``)."""
    return 0.5 - 0.5 * np.cos(2.0 * np.pi * np.arange(n) / n)


def butter2_highpass(fc: float, fs: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The second-order Butterworth high-pass at ``fc`` [Hz] for samples at ``fs`` [Hz]: ``(b, a)``.

    The analog prototype s^2 / (s^2 + sqrt(2) w s + w^2) through the bilinear transform, its corner
    pre-warped (K = tan(pi fc / fs)): the coefficients scipy.signal.butter(2, fc, "highpass", fs=fs)
    gives (equal to rounding, tests/unit/simulation/test_oscillation.py). Written out because importing
    scipy.signal costs about half a second of every ``dathc simulate`` (issue 22).
    """
    k = np.tan(np.pi * fc / fs)
    r2 = np.sqrt(2.0)
    norm = 1.0 / (1.0 + r2 * k + k * k)
    b = np.array([norm, -2.0 * norm, norm])
    a = np.array([1.0, 2.0 * (k * k - 1.0) * norm, (1.0 - r2 * k + k * k) * norm])
    return b, a


def _biquad(
    b: NDArray[np.float64], a: NDArray[np.float64], x: NDArray[np.float64], z0: float, z1: float
) -> NDArray[np.float64]:
    """One pass of a biquad (transposed direct form II) from the state ``(z0, z1)``."""
    y = np.empty_like(x)
    for i in range(x.size):
        xi = x[i]
        yi = b[0] * xi + z0
        z0 = b[1] * xi - a[1] * yi + z1
        z1 = b[2] * xi - a[2] * yi
        y[i] = yi
    return y


def highpass(x: NDArray[np.float64], fc: float, fs: float) -> NDArray[np.float64]:
    """``x`` high-passed at ``fc`` [Hz] without phase shift: :func:`butter2_highpass` forward and backward
    over the signal padded at both ends by its odd extension (9 samples), each pass started from the
    filter's steady state for the first sample, as scipy.signal.sosfiltfilt does for one section."""
    b, a = butter2_highpass(fc, fs)
    x = np.asarray(x, dtype=float)
    pad = min(9, x.size - 1)
    ext = np.concatenate([2 * x[0] - x[pad:0:-1], x, 2 * x[-1] - x[-2 : -pad - 2 : -1]])
    # the state that a constant input keeps: (I - A) z = B for the transposed direct form II
    m = np.array([[1.0 + a[1], -1.0], [a[2], 1.0]])
    zi = np.linalg.solve(m, np.array([b[1] - a[1] * b[0], b[2] - a[2] * b[0]]))
    run = _jit_biquad()
    fwd = run(b, a, ext, zi[0] * ext[0], zi[1] * ext[0])
    back = run(b, a, fwd[::-1].copy(), zi[0] * fwd[-1], zi[1] * fwd[-1])
    return np.ascontiguousarray(back[::-1][pad : pad + x.size])


@functools.cache
def _jit_biquad() -> Callable[..., NDArray[np.float64]]:
    """:func:`_biquad` compiled (numba, cached on disk), once, on first use."""
    from numba import njit

    return njit(cache=True)(_biquad)  # type: ignore[no-any-return]


def window_features(
    windows: NDArray[np.float64], fs: float, settings: OscillationSettings
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Features of windows of a high-passed signal sampled at ``fs`` [Hz], one window a row: half
    peak-to-peak [unit of the signal], dominant frequency [Hz] (Hann-windowed periodogram between the
    high-pass and 50 Hz), the share of that band's power within 20 % of it [-] and the ratio of the
    second half's peak-to-peak to the first half's [-]."""
    n = windows.shape[1]
    amp = 0.5 * np.ptp(windows, axis=1)
    half = n // 2
    first, second = np.ptp(windows[:, :half], axis=1), np.ptp(windows[:, half:], axis=1)
    lasting = np.divide(second, first, out=np.zeros_like(first), where=first > 0.0)
    nfft = max(4096, n)
    centred = windows - windows.mean(axis=1, keepdims=True)
    P = np.abs(np.fft.rfft(centred * hann(n), n=nfft, axis=1)) ** 2
    f = np.fft.rfftfreq(nfft, 1.0 / fs)
    band = (f >= settings.highpass) & (f <= min(50.0, fs / 2))
    fb, Pb = f[band], P[:, band]
    peak = fb[np.argmax(Pb, axis=1)] if fb.size else np.zeros(len(windows))
    near = np.abs(fb[None, :] - peak[:, None]) <= 0.2 * peak[:, None]
    total = Pb.sum(axis=1)
    share = np.divide((Pb * near).sum(axis=1), total, out=np.zeros_like(total), where=total > 0.0)
    return amp, peak, share, lasting


def detect_oscillation(
    t: NDArray[np.float64], speed: NDArray[np.float64], phi: NDArray[np.float64], u: NDArray[np.float64],
    settings: OscillationSettings | None = None,
) -> list[Oscillation]:  # fmt: skip
    """The intervals of sustained oscillation of ``speed`` [m/s] (module docstring).

    Parameters
    ----------
    t : ndarray
        Equally spaced sample times [s].
    speed : ndarray
        The stage speed [m/s] (the innermost stage's, the cylinder's extension speed).
    phi, u : ndarray
        Beam angle [rad] and PDCV command [-] at the samples.
    settings : OscillationSettings, optional
        Thresholds (defaults: :class:`OscillationSettings`).

    Returns
    -------
    list of Oscillation
        In time order.
    """
    from numpy.lib.stride_tricks import sliding_window_view

    st = settings or OscillationSettings()
    if t.size < 16:
        return []
    dt = float(t[1] - t[0])
    fs = 1.0 / dt
    n_win, n_step = max(8, int(round(st.window / dt))), max(1, int(round(st.step / dt)))
    if t.size < max(n_win, 16):
        return []
    hp = highpass(speed, st.highpass, fs)
    starts = np.arange(0, t.size - n_win + 1, n_step)
    sign = sliding_window_view(np.sign(u), n_win)[starts]
    # a window never straddles a command step, nor a stop at rest
    one_phase = (sign[:, 0] != 0.0) & np.all(sign == sign[:, :1], axis=1)
    amp, freq, share, lasting = window_features(sliding_window_view(hp, n_win)[starts], fs, st)
    ok = (
        one_phase
        & (amp >= st.amplitude)
        & (share >= st.concentration)
        & (freq * st.window >= st.cycles)
        & (lasting >= st.persistence)
    )
    flagged = [
        (int(a), int(a) + n_win, "raising" if sign[k, 0] > 0 else "lowering", float(amp[k]), float(freq[k]))
        for k, a in enumerate(starts)
        if ok[k]
    ]
    return _intervals(flagged, t, phi, st)


def _intervals(
    flagged: list[tuple[int, int, str, float, float]], t: NDArray[np.float64], phi: NDArray[np.float64],
    st: OscillationSettings,
) -> list[Oscillation]:  # fmt: skip
    """Consecutive (overlapping) flagged windows of one phase joined into intervals of ``min_duration``."""
    out: list[Oscillation] = []
    group: list[tuple[int, int, str, float, float]] = []

    def close() -> None:
        if not group:
            return
        a, b = group[0][0], group[-1][1] - 1
        if t[b] - t[a] >= st.min_duration - 1e-9:
            amp = max(g[3] for g in group)
            freq = float(np.median([g[4] for g in group]))
            out.append(Oscillation(group[0][2], float(t[a]), float(t[b]), float(phi[a]), float(phi[b]), amp, freq))
        group.clear()

    for w in flagged:
        if group and (w[0] >= group[-1][1] or w[2] != group[-1][2]):
            close()
        group.append(w)
    close()
    return out


def cause(phase: str, load: float, dp_rod: float, dp_cap: float, valve: str) -> str:
    """What meters the motion while it oscillates, in words, from the interval's means.

    Parameters
    ----------
    phase : str
        ``"raising"`` (the cylinder extends, oil leaves the rod side) or ``"lowering"``.
    load : float
        Mean cylinder load F [N], compression positive (Eq. 31).
    dp_rod, dp_cap : float
        Mean pressure drops across the rod-side valve ``p2 - p_B`` and the cap-side valve ``p1 - p_A`` [Pa].
    valve : str
        The load-holding valves' name (``"counterbalance valve"``).

    Returns
    -------
    str
        ``"the rod-side counterbalance valve meters a resistive load"``, or empty when no valve on the
        outlet side holds more than :data:`METERING_DROP`.
    """
    side, drop = ("rod", dp_rod) if phase == "raising" else ("cap", dp_cap)
    if drop < METERING_DROP:
        return ""
    opposes = load > 0.0 if phase == "raising" else load < 0.0
    return f"the {side}-side {valve} meters {'a resistive' if opposes else 'an overrunning'} load"


METERING_DROP = 0.5e6
"""Mean pressure drop across the outlet's load-holding valve above which it counts as metering [Pa]."""
