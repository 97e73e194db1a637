"""Read pfsinter runs (HDF5 fields, XDMF, CSV time series) and analyse them."""
from .reader import Run, read_series  # noqa: F401
