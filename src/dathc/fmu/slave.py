"""The erecting system as an FMI 2.0 co-simulation slave (pythonfmu): what runs inside the FMU.

An FMU written by ``dathc export-fmu`` (:mod:`dathc.fmu.build`) holds the system file it was
exported from (``resources/system.toml``, as the user wrote it) and a three-line script whose class
derives from :class:`ErectingSystemSlave`; pythonfmu's binary loads that script into the importing
tool's Python interpreter, which must have dathc installed (docs/fmu.md).

Variables (SI, the unit in each description):

* inputs: ``command``, the PDCV command [-] in [-1, 1] (positive extends), and ``pump_speed``
  [rev/s], both held over each communication step;
* outputs: every state of the model by its name in :mod:`dathc.model.layout` (``x1..xN``,
  ``v1..vN``, ``p_pump``, ``p_supply``, ``p_A``, ``p_B``, ``p1``, ``p2``, ``x_spool``, ``chi1``,
  ``chi2``), the outputs ``F``, ``q_pump``, ``q1``, ``q2``, ``phi`` (the beam angle), and the
  Boolean ``overspeed`` (:class:`dathc.simulation.stepper.OnlineDetector`) with ``overspeed_onset``
  [s] (-1 while none);
* parameters: every scalar key of the system file (``cylinder.d1``, ``beam.G``, ...; for a cylinder
  of N != 2 stages its list elements ``cylinder.diameters[0]`` ...) but ``pump.speed`` (the input),
  started at the file's resolved value; a changed value is applied as a sweep applies a factor
  (:func:`dathc.sweep.keys.apply_values`: the key's range, the file's cross-field rules, derived
  defaults following their sources unless changed themselves), plus ``rtol`` and the Boolean
  ``follow_profile`` (true: follow the file's ``[command]`` profile, ignoring the ``command`` input).
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Callable
from pathlib import Path
from typing import Any

from pythonfmu import Boolean, Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Real
from pythonfmu.default_experiment import DefaultExperiment
from pythonfmu.enums import Fmi2Status

SYSTEM_FILE = "system.toml"
"""The system file's name among the FMU's resources."""

OUTPUT_EXTRAS = ("F", "q_pump", "q1", "q2", "phi")
"""The model outputs (:mod:`dathc.model.layout`) an FMU gives besides the states."""

NOT_PARAMETERS = ("pump.speed",)
"""System-file keys that are inputs of the FMU instead of parameters."""


def parameter_keys(base: Any) -> dict[str, tuple[float, str]]:
    """``{key: (resolved SI value, description)}`` of every FMU parameter of a sweep base
    (:class:`dathc.sweep.keys.Base`): the scalar keys of its active tables, or, for N != 2, the
    keys that are not two-stage keys and the cylinder list elements."""
    from dathc.io.config import read_values, resolved_toml
    from dathc.io.config_keys import SECTIONS, STAGE_LISTS, VALVES
    from dathc.model.components.cylinder import TWO_STAGE_KEYS

    loaded = base.loaded
    text = resolved_toml(loaded.system, loaded.settings, source="FMU", origin=loaded.origin or None)
    resolved = read_values(tomllib.loads(text))
    two_stage = {k for _, pair, _ in TWO_STAGE_KEYS for k in pair}
    n = base.n_stages
    out: dict[str, tuple[float, str]] = {}
    for section, specs in SECTIONS.items():
        if section in VALVES and section != loaded.system.holding:
            continue
        for name, spec in specs.items():
            key = f"{section}.{name}"
            if key in NOT_PARAMETERS or (section == "cylinder" and n != 2 and name in two_stage):
                continue
            if key in resolved.given:
                out[key] = (resolved.given[key], _describe(spec))
    if n != 2:
        for name, values in resolved.lists.items():
            spec = STAGE_LISTS[name].spec
            for i, v in enumerate(values):
                out[f"cylinder.{name}[{i}]"] = (v, _describe(spec))
    return out


def _describe(spec: Any) -> str:
    """A parameter's description: its meaning and SI unit (``"bore of the barrel, d1 [m]"``)."""
    meaning = (spec.doc or spec.kind).split(". ")[0].rstrip(".")
    return f"{meaning} [{spec.si or '-'}]"


class ErectingSystemSlave(Fmi2Slave):
    """The erecting system of the FMU's ``resources/system.toml``, stepped by
    :class:`dathc.simulation.stepper.Stepper` (one integrator restart per communication step)."""

    author = "dathc"
    description = "Hydraulic erecting system with a double-acting telescopic cylinder (dathc)"

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        from dathc.io.config import system_file_from_dict
        from dathc.sweep.keys import Base

        path = Path(self.resources or ".") / SYSTEM_FILE
        raw = tomllib.loads(path.read_text(encoding="utf-8"))
        loaded = system_file_from_dict(raw)
        self._base = Base(raw=raw, loaded=loaded)
        sp, settings = loaded.system, loaded.settings
        self.default_experiment = DefaultExperiment(
            start_time=0.0,
            stop_time=settings.t_end or sp.command.t_end,
            step_size=settings.dt_out,
            tolerance=settings.rtol,
        )
        self._starts = parameter_keys(self._base)
        self._params = {key: value for key, (value, _) in self._starts.items()}
        self.rtol = settings.rtol
        self.follow_profile = False
        tc, uc = sp.command.arrays()
        from dathc.model.system import command as command_at

        self.command = float(command_at(0.0, tc, uc))
        self.pump_speed = sp.pump.speed
        self.overspeed = False
        self.overspeed_onset = -1.0
        self._stepper: Any = None
        self._values: dict[str, float] = {}
        lay = sp.layout
        docs = {v.name: f"{v.doc} [{v.unit}]" for v in lay.states + lay.outputs}
        self._outputs = list(lay.state_names) + list(OUTPUT_EXTRAS)
        self._register_inputs()
        for name in self._outputs:
            self._values[name] = 0.0
            self._real(name, Fmi2Causality.output, docs[name], getter=self._output_getter(name))
        self.register_variable(
            Boolean(
                "overspeed",
                causality=Fmi2Causality.output,
                variability=Fmi2Variability.discrete,
                description="overspeed descent seen so far (the detector's two signatures, held 0.1 s)",
            )
        )
        self._real("overspeed_onset", Fmi2Causality.output, "when the overspeed descent began, -1 while none [s]")
        for key, (_, doc) in self._starts.items():
            self._real(
                key,
                Fmi2Causality.parameter,
                doc,
                variability=Fmi2Variability.fixed,
                initial=Fmi2Initial.exact,
                getter=self._param_getter(key),
                setter=self._param_setter(key),
            )
        self._real(
            "rtol",
            Fmi2Causality.parameter,
            "relative tolerance of the integrator [-]",
            variability=Fmi2Variability.fixed,
            initial=Fmi2Initial.exact,
        )
        self.register_variable(
            Boolean(
                "follow_profile",
                causality=Fmi2Causality.parameter,
                variability=Fmi2Variability.fixed,
                initial=Fmi2Initial.exact,
                description="follow the system file's [command] profile, ignoring the command input",
            ),
            nested=False,
        )

    def to_xml(self, model_options: dict[str, str] | None = None) -> Any:
        """pythonfmu's model description, with ``ModelStructure/InitialUnknowns``: every output, whose
        value after initialization is calculated (FMI 2.0, section 2.2.8)."""
        from xml.etree.ElementTree import SubElement

        root = super().to_xml(model_options or {})
        structure = root.find("ModelStructure")
        unknowns = SubElement(structure, "InitialUnknowns")
        for i, var in enumerate(self.vars.values()):
            if var.causality == Fmi2Causality.output:
                SubElement(unknowns, "Unknown", attrib={"index": str(i + 1)})
        return root

    def _register_inputs(self) -> None:
        self._real("command", Fmi2Causality.input, "PDCV command, -1 to 1, positive extends [-]")
        self._real("pump_speed", Fmi2Causality.input, "pump shaft speed [rev/s]")

    def _real(self, name: str, causality: Fmi2Causality, description: str, **kwargs: Any) -> None:
        variability = kwargs.pop("variability", Fmi2Variability.continuous)
        self.register_variable(
            Real(name, causality=causality, variability=variability, description=description, **kwargs),
            nested=False,
        )

    def _output_getter(self, name: str) -> Callable[[], float]:
        return lambda: self._values[name]

    def _param_getter(self, key: str) -> Callable[[], float]:
        return lambda: self._params[key]

    def _param_setter(self, key: str) -> Callable[[float], None]:
        def put(value: float) -> None:
            self._params[key] = float(value)

        return put

    def exit_initialization_mode(self) -> None:
        """Build the system with the parameters set, and the stepper from rest."""
        from dathc.simulation.stepper import Stepper

        try:
            self._stepper = Stepper(self._system(), rtol=self.rtol)
        except ValueError as exc:  # a parameter dathc refuses (ConfigError, DesignError): one line, then fail
            self.log(f"dathc: error: {str(exc).splitlines()[0]}", Fmi2Status.error)
            raise
        self._publish()

    def _system(self) -> Any:
        from dathc.io.config import build_system
        from dathc.sweep.keys import apply_values, parse_key

        changed = {key: v for key, v in self._params.items() if v != self._starts[key][0]}
        if not changed:
            return self._base.loaded.system
        values = apply_values(self._base, {parse_key(key, "parameters"): v for key, v in changed.items()})
        return build_system(values).system

    def do_step(self, current_time: float, step_size: float) -> bool:
        """Advance one communication step with the inputs held (the profile's command with ``follow_profile``)."""
        st = self._stepper
        if st is None or not math.isclose(current_time, st.t, rel_tol=0.0, abs_tol=1e-9 * max(1.0, st.t)):
            return False  # no state to roll back to: only forward steps from the time reached
        u = None if self.follow_profile else self.command
        from dathc.errors import SimulationError

        try:
            st.step(step_size, command=u, pump_speed=self.pump_speed, follow_profile=self.follow_profile)
        except (SimulationError, ValueError) as exc:  # an input out of range, a failed integration: one line
            self.log(f"dathc: error: {str(exc).splitlines()[0]}", Fmi2Status.error)
            raise  # pythonfmu turns it into fmi2Error (a False return would not stop the master)
        self._publish()
        return True

    def terminate(self) -> None:
        """Free the integrator's memory."""
        if self._stepper is not None:
            self._stepper.close()

    def _publish(self) -> None:
        values = self._stepper.values()
        for name in self._outputs:
            self._values[name] = values[name]
        self.overspeed = self._stepper.overspeed
        onset = self._stepper.detector.onset_time
        self.overspeed_onset = -1.0 if onset is None else onset
