"""The simulation result: time series with named columns, events and a summary."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, overload

import numpy as np
from numpy.typing import NDArray

from dathc.model.layout import layout

if TYPE_CHECKING:
    from collections.abc import Sequence
    from pathlib import Path

    import pandas as pd
    import xarray as xr
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

Column = tuple[str, str, str]
"""A time-series column: name, SI unit, meaning."""


def columns(n_stages: int = 2) -> tuple[Column, ...]:
    """The time-series columns of an N-stage run, generated from the model's layout
    (:mod:`dathc.model.layout`): time, every stage's position, then velocity, the beam angle, the
    load, the circuit's pressures, the pump flow, the command and (two stages) the margin of
    inequality (4)."""
    lay = layout(n_stages)
    var = {v.name: v for v in lay.states + lay.outputs}
    stages = [var[f"x{k}"] for k in range(1, n_stages + 1)] + [var[f"v{k}"] for k in range(1, n_stages + 1)]
    rest = [var[n] for n in ("phi", "F", "p_pump", "p_supply", "p_A", "p_B", "p1", "p2", "q_pump", "u")]
    out: list[Column] = [("t", "s", "time"), *((v.name, v.unit, v.doc) for v in stages + rest)]
    if n_stages == 2:  # inequality (4) is the paper's, written for two stages only
        out.append(("margin4", "N", "margin of inequality (4), = F12 (S1 + S3)/S1 when stage 1 is off its stops"))
    return tuple(out)


def extra_columns(n_stages: int = 2) -> tuple[Column, ...]:
    """Further diagnostic columns the simulation also records: port flows, every stage's end-stop
    contact force and the spool position."""
    lay = layout(n_stages)
    var = {v.name: v for v in lay.states + lay.outputs}
    names = ["q1", "q2", *(f"F{k - 1}{k}" for k in range(1, n_stages + 1)), "x_spool"]
    return tuple((var[n].name, var[n].unit, var[n].doc) for n in names)


def stages_of(data: Mapping[str, object]) -> int:
    """N of a run's time series: the number of stage positions ``x1, x2, ...`` in it."""
    n = 0
    while f"x{n + 1}" in data:
        n += 1
    return n


COLUMNS = columns(2)
"""The time-series columns of a two-stage run: name, unit, meaning."""

EXTRA_COLUMNS = extra_columns(2)
"""Further diagnostic columns of a two-stage run."""

UNITS: dict[str, str] = {n: u for k in range(2, 7) for n, u, _ in columns(k) + extra_columns(k)}
"""The SI unit of every column name of any N."""


@dataclass
class Event:
    """A moment in a run worth naming (command step, onset of overspeed, ...)."""

    t: float
    kind: str
    text: str

    def to_dict(self) -> dict[str, Any]:
        """``{"t", "kind", "text"}``, as stored in ``summary.json``."""
        return {"t": self.t, "kind": self.kind, "text": self.text}


@dataclass(repr=False)
class SimulationResult:
    """Outcome of one simulation.

    Attributes
    ----------
    data : dict of str to ndarray
        Time series, SI, keyed by the names in :data:`COLUMNS` and :data:`EXTRA_COLUMNS`.
    summary : RunSummary
        Verdicts and key numbers, SI (:class:`dathc.simulation.summary.RunSummary`; a read-only
        mapping over its ``summary.json`` form, so ``summary["erected"]`` reads too).
    events : list of Event
        Named moments, in time order.
    meta : dict
        Case, load, solver settings and anything needed to re-run.
    """

    data: dict[str, NDArray[np.float64]]
    summary: Mapping[str, Any] = field(default_factory=dict)
    events: list[Event] = field(default_factory=list)
    meta: dict[str, Any] = field(default_factory=dict)

    def __getitem__(self, name: str) -> NDArray[np.float64]:
        return self.data[name]

    # ------------------------------------------------------------------ identity and display

    def _who(self) -> str:
        """``case 3, load F1`` (either part only if known), or an empty string."""
        case = self.meta.get("case", self.summary.get("case"))
        load = self.meta.get("load", self.summary.get("load"))
        parts = ([f"case {case}"] if case is not None else []) + ([f"load {load}"] if load is not None else [])
        return ", ".join(parts)

    def _headline(self) -> str | None:
        """The one-line verdict, None for a summary without one."""
        from dathc.simulation.verdict import headline

        if "erected" not in self.summary and "overspeed_descent" not in self.summary:
            return None
        return headline(self.summary)

    def _span(self) -> tuple[float, int]:
        t = self.data.get("t")
        if t is None or len(t) == 0:
            return 0.0, 0
        return float(t[-1] - t[0]), len(t)

    def __repr__(self) -> str:
        duration, n = self._span()
        parts = [p for p in (self._who(), f"{duration:.2f} s", f"{n} samples", self._headline()) if p]
        return f"SimulationResult({', '.join(parts)})"

    def _repr_html_(self) -> str:
        """A small table of the key numbers (Jupyter)."""
        import html

        s = self.summary
        duration, n = self._span()
        erected = s.get("erected")

        def num(key: str, scale: float, fmt: str) -> str:
            v = s.get(key)
            return "" if not isinstance(v, int | float) or isinstance(v, bool) else format(v * scale, fmt)

        rows: list[tuple[str, str]] = []
        who = self._who()
        if who:
            rows.append(("run", who))
        head = self._headline()
        if head is not None:
            rows.append(("verdict", head))
        if "lambda" in s:
            rows.append(("lambda (Eq. 9)", num("lambda", 1.0, ".2f")))
        if erected is not None:
            rows.append(("erected", "yes" if erected else "no"))
        if "max_angle" in s:
            rows.append(("max beam angle [deg]", num("max_angle", 180.0 / math.pi, ".1f")))
        if "peak_retraction_speed" in s:  # a run never erected never lowers from the top: no peak speed
            peak = "" if erected is False else num("peak_retraction_speed", 1e3, ".0f")
            rows.append(("peak retraction speed [mm/s]", peak))
        if "steady_retraction_speed" in s:
            rows.append(("steady retraction speed [mm/s]", num("steady_retraction_speed", 1e3, ".0f")))
        if "onset_time" in s:
            rows.append(("onset of overspeed [s]", num("onset_time", 1.0, ".2f")))
        if "relief_pressure" in s:
            rows.append(("relief setting [MPa]", num("relief_pressure", 1e-6, ".1f")))
        rows.append(("duration [s]", f"{duration:.2f}"))
        rows.append(("samples", str(n)))
        h = html.escape
        body = "".join(
            f'<tr><th style="text-align:left">{h(k)}</th><td style="text-align:left">{h(v)}</td></tr>' for k, v in rows
        )
        warnings = [str(w) for w in s.get("warnings", []) or []]
        if warnings:
            items = "".join(f"<li>{h(w)}</li>" for w in warnings)
            body += (
                '<tr><th style="text-align:left">warnings</th>'
                f'<td style="text-align:left"><ul style="margin:0;padding-left:1.2em">{items}</ul></td></tr>'
            )
        return f"<table><caption>SimulationResult</caption>{body}</table>"

    # ------------------------------------------------------------------ data

    def to_frame(self, extra: bool = False) -> pd.DataFrame:
        """The time series as a pandas DataFrame, SI, time [s] as the index ``"t"``.

        Parameters
        ----------
        extra : bool
            Add the diagnostic columns of :data:`EXTRA_COLUMNS`.

        Returns
        -------
        DataFrame
            One column per quantity of :data:`COLUMNS` (after ``t``), the index ``"t"`` [s];
            ``df.attrs["units"]`` maps each column to its unit, and ``df.attrs`` holds ``case``
            and ``load`` when known. The same shape as :func:`dathc.io.rundir.load_run` returns.
        """
        import pandas as pd

        n = stages_of(self.data)
        spec = columns(n) + (extra_columns(n) if extra else ())
        names = [n for n, _, _ in spec if n != "t" and n in self.data]
        index = pd.Index(np.asarray(self.data["t"], dtype=float), name="t")
        df = pd.DataFrame({n: self.data[n] for n in names}, index=index)
        units = {n: u for n, u, _ in spec if n in names}
        attrs: dict[str, Any] = {"units": units}
        for key in ("case", "load"):
            value = self.meta.get(key, self.summary.get(key))
            if value is not None:
                attrs[key] = value
        df.attrs.update(attrs)
        return df

    def to_xarray(self, extra: bool = False) -> xr.Dataset:
        """The time series as an :class:`xarray.Dataset`, SI, with units in the attributes.

        Parameters
        ----------
        extra : bool
            Add the diagnostic columns of :data:`EXTRA_COLUMNS`.

        Returns
        -------
        xarray.Dataset
            One variable per column of :meth:`to_frame` over the coordinate ``t`` [s]; every variable
            (and ``t``) has ``attrs["units"]`` (``"m/s"``) and ``attrs["long_name"]`` (its meaning);
            the dataset's attributes hold ``case``, ``load`` and ``system`` (its file) when known and ``verdict``,
            the one-line verdict, when the run has one.
        """
        import xarray as xr

        n = stages_of(self.data)
        spec = {name: (unit, doc) for name, unit, doc in columns(n) + (extra_columns(n) if extra else ())}
        frame = self.to_frame(extra=extra)
        ds = xr.Dataset.from_dataframe(frame)
        for name in [*ds.data_vars, "t"]:
            unit, doc = spec[str(name)]
            ds[name].attrs.update(units=unit, long_name=doc)
        attrs = {k: v for k, v in frame.attrs.items() if k != "units"}
        rig = self.meta.get("system")
        if rig is not None:
            attrs["system"] = str(rig)
        head = self._headline()
        if head is not None:
            attrs["verdict"] = head
        ds.attrs.update(attrs)
        return ds

    # ------------------------------------------------------------------ plots

    def _plot_summary(self) -> dict[str, Any]:
        """The summary the plots read: case, load and rig from the meta, then the run's summary."""
        summary: dict[str, Any] = {k: self.meta[k] for k in ("case", "load", "system") if k in self.meta}
        summary.update(self.summary)
        return summary

    @overload
    def plot(
        self, path: str | Path | None = None, *, panels: str | Sequence[str] | None = None, ax: Axes, fig: None = None
    ) -> Axes: ...

    @overload
    def plot(
        self,
        path: str | Path | None = None,
        *,
        panels: str | Sequence[str] | None = None,
        ax: Sequence[Axes],
        fig: None = None,
    ) -> list[Axes]: ...

    @overload
    def plot(
        self,
        path: str | Path | None = None,
        *,
        panels: str | Sequence[str] | None = None,
        ax: None = None,
        fig: Figure | None = None,
    ) -> Figure: ...

    def plot(
        self,
        path: str | Path | None = None,
        *,
        panels: str | Sequence[str] | None = None,
        ax: Axes | Sequence[Axes] | None = None,
        fig: Figure | None = None,
    ) -> Figure | Axes | list[Axes]:
        """Draw the run: into your axes as pandas does (``res.plot(ax=ax)``), else the whole figure.

        ``res.plot(ax=ax)`` draws one panel, the stages' velocities (where an overspeed descent
        shows), and returns ``ax``; ``panels="pressure"`` picks another, and a sequence of axes takes
        one panel each (``res.plot(ax=[a, b], panels=("velocity", "pressure"))`` returns the list).
        Without ``ax`` it is :meth:`figure`: every panel in a pyplot-free Figure, returned. Never
        changes the matplotlib backend.

        Parameters
        ----------
        path : str or Path, optional
            File to write: PNG, SVG or PDF after its suffix (any other suffix is a ValueError).
        panels : str or sequence of str, optional
            Which panels, from ``displacement``, ``velocity``, ``pressure``, ``angle``, ``margin``
            (default: ``velocity`` into one Axes; every panel into a figure).
        ax : Axes or sequence of Axes, optional
            Draw into these axes, one per panel; the caller's figure keeps its title.
        fig : Figure, optional
            An empty figure to draw every panel (or ``panels``) into.

        Returns
        -------
        Axes, list of Axes or Figure
            The Axes given (a list for a sequence of them); without ``ax``, the figure drawn into.
        """
        if ax is None:
            return self.figure(path, panels=panels, fig=fig)
        from matplotlib.axes import Axes as _Axes

        from dathc.simulation.plot_run import DEFAULT_PANEL, plot_run

        single = isinstance(ax, _Axes)
        chosen = DEFAULT_PANEL if panels is None and single else panels
        plot_run(self.to_frame(), self._plot_summary(), path=path, panels=chosen, ax=ax, fig=fig)
        return ax if single else list(ax)  # type: ignore[return-value, arg-type]

    def figure(
        self,
        path: str | Path | None = None,
        *,
        panels: str | Sequence[str] | None = None,
        fig: Figure | None = None,
    ) -> Figure:
        """Positions, speeds, pressures, beam angle and margin (4), as a pyplot-free Figure titled with
        the rig, lambda (Eq. 9) and the verdict.

        Never changes the matplotlib backend: in a notebook the returned figure shows inline; to
        draw into your own figure pass ``fig=plt.figure()`` (or axes to :meth:`plot`).

        Parameters
        ----------
        path : str or Path, optional
            File to write: PNG, SVG or PDF after its suffix (any other suffix is a ValueError).
        panels : str or sequence of str, optional
            Which panels, from ``displacement``, ``velocity``, ``pressure``, ``angle``, ``margin``
            (default all that the run has).
        fig : Figure, optional
            An empty figure to draw the panels into.

        Returns
        -------
        Figure
            The figure drawn into.
        """
        from dathc.simulation.plot_run import plot_run

        return plot_run(self.to_frame(), self._plot_summary(), path=path, panels=panels, fig=fig)
