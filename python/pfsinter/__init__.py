"""Read pfsinter runs (HDF5 fields, XDMF, CSV time series) and analyse them."""
from .reader import (Run, dense_fields, fields_from_grains, grain_ids, grain_phi,  # noqa: F401
                     grain_stack, read_frame, read_series)
