"""Integrators behind one protocol (:mod:`dathc.solvers.base`): CVODE through its C interface and
scipy's LSODA and Radau, registered in :data:`dathc.solvers.driver.BACKENDS`. Uses :mod:`dathc.model`."""
