"""The compiled model: the declared layout, the components (pure physics, SI) and the assembled
system, with the design constraint and the paper's parameter tables it is built from.

Imports nothing of dathc but :mod:`dathc.errors` and :mod:`dathc.units`.
"""
