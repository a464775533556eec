"""Integrators behind one protocol (:mod:`dathc.solvers.base`): CVODE through its C interface and
scipy's LSODA and Radau, registered in :data:`dathc.solvers.driver.BACKENDS`. They know no model:
a problem brings its compiled functions (:class:`dathc.solvers.base.Model`); no module here imports
:mod:`dathc.model`."""
