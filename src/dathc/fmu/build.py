"""Build an FMI 2.0 co-simulation FMU of a system file with pythonfmu (``dathc export-fmu``).

The FMU holds the system file as given (``resources/system.toml``), a three-line script naming the
slave class (:class:`dathc.fmu.slave.ErectingSystemSlave`) and pythonfmu's own binaries and Python
files; its model description (variables, default experiment) is pythonfmu's, from an instance of
the slave on that file. The FMU runs dathc from the importing tool's Python interpreter (docs/fmu.md).
"""

from __future__ import annotations

import contextlib
import importlib.util
import shutil
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

MODEL_NAME = "DathcErectingSystem"
"""The FMU's model name and model identifier (its binaries are named after it)."""

SCRIPT = f'''"""dathc's erecting system as an FMI 2.0 co-simulation slave, written by dathc export-fmu."""

from dathc.fmu.slave import ErectingSystemSlave


class {MODEL_NAME}(ErectingSystemSlave):
    """The slave pythonfmu loads; everything it does is in dathc.fmu.slave."""
'''
"""The script pythonfmu packs and loads (its module name is the file's stem)."""

MODULE = "dathc_fmu_slave"
"""The script's module name inside the FMU."""


def fmu_available() -> str | None:
    """Why an FMU cannot be built here (pythonfmu missing), or None."""
    if importlib.util.find_spec("pythonfmu") is None:
        return "pythonfmu is not installed; pip install 'dathc[fmu]' (or pip install pythonfmu)"
    return None


@contextlib.contextmanager
def _import_state() -> Iterator[None]:
    """Leave ``sys.path`` and ``sys.modules`` as they were: pythonfmu's builder puts the script's
    folder on the path and imports the script by name."""
    path = list(sys.path)
    modules = set(sys.modules)
    try:
        yield
    finally:
        sys.path[:] = path
        for name in set(sys.modules) - modules:
            if name == MODULE or name.startswith("pythonfmu_"):
                del sys.modules[name]


def build_fmu(system: str | Path, dest: str | Path) -> Path:
    """Write the FMU of the system file ``system`` to ``dest``.

    The file is read and checked first as ``dathc simulate`` reads it
    (:func:`dathc.io.config.load_system_file`) and packed as written; ``dest`` is written as it is
    (the CLI checks it first and replaces only a file of dathc's: :func:`dathc.io.outputs.write_file`).

    Raises
    ------
    ConfigError
        For a system file dathc refuses (one line naming the file or the key).
    ValueError
        When pythonfmu is not installed.
    """
    from dathc.io.config import load_system_file
    from dathc.io.tomlfile import read_input

    load_system_file(system)  # a bad file is refused before pythonfmu runs
    system_text = read_input(system, "system file", f"dathc init {system}").decode("utf-8")
    missing = fmu_available()
    if missing is not None:
        raise ValueError(f"export-fmu: {missing}")
    from pythonfmu import FmuBuilder

    with tempfile.TemporaryDirectory(prefix="dathc-fmu-") as tmp:
        work = Path(tmp)
        src = work / "src"
        src.mkdir()
        script = src / f"{MODULE}.py"
        script.write_text(SCRIPT, encoding="utf-8")
        system = src / "system.toml"
        system.write_text(system_text, encoding="utf-8")
        built = work / f"{MODEL_NAME}.fmu"
        with _import_state():
            try:
                # pythonfmu loads the slave into the importing process once only (its issue 228): say so
                FmuBuilder.build_FMU(
                    script, dest=built, project_files=[system], canBeInstantiatedOnlyOncePerProcess=True
                )
            except (ImportError, AttributeError, TypeError, KeyError, RuntimeError, OSError) as exc:
                text = str(exc).splitlines()[0] if str(exc).strip() else ""
                raise ValueError(
                    f"export-fmu: pythonfmu could not build the FMU ({type(exc).__name__}: {text})"
                ) from exc
        shutil.copyfile(built, dest)
    return Path(dest)
