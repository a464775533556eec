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


def window_features(
    windows: NDArray[np.float64], fs: float, settings: OscillationSettings
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Features of windows of a high-passed signal sampled at ``fs`` [Hz], one window a row: half
    peak-to-peak [unit of the signal], dominant frequency [Hz] (Hann-windowed periodogram between the
    high-pass and 50 Hz), the share of that band's power within 20 % of it [-] and the ratio of the
    second half's peak-to-peak to the first half's [-]."""
    from scipy.signal import get_window

    n = windows.shape[1]
    amp = 0.5 * np.ptp(windows, axis=1)
    half = n // 2
    first, second = np.ptp(windows[:, :half], axis=1), np.ptp(windows[:, half:], axis=1)
    lasting = np.divide(second, first, out=np.zeros_like(first), where=first > 0.0)
    nfft = max(4096, n)
    centred = windows - windows.mean(axis=1, keepdims=True)
    P = np.abs(np.fft.rfft(centred * get_window("hann", n), n=nfft, axis=1)) ** 2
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
    from scipy import signal

    st = settings or OscillationSettings()
    if t.size < 16:
        return []
    dt = float(t[1] - t[0])
    fs = 1.0 / dt
    n_win, n_step = max(8, int(round(st.window / dt))), max(1, int(round(st.step / dt)))
    if t.size < max(n_win, 16):
        return []
    sos = signal.butter(2, st.highpass, btype="highpass", fs=fs, output="sos")
    hp = signal.sosfiltfilt(sos, speed)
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
