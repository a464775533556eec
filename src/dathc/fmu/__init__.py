"""FMU export: the erecting system as an FMI 2.0 co-simulation FMU (pythonfmu), ``dathc export-fmu``.

:func:`dathc.fmu.build.build_fmu` writes the FMU; :mod:`dathc.fmu.slave` is what runs inside it.
pythonfmu is imported only there (``pip install dathc[fmu]``). docs/fmu.md says what an importing
tool needs.
"""
