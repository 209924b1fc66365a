"""Ocean models for the engine: a NetCDF file, or an ``xarray.Dataset`` read
with the NetCDF reader's own rules (variable discovery, CF decoding, grids,
layers, rotation, masks), lazily: only the hyperslabs the engine asks for
are loaded, so a Dask-backed dataset computes only the region and times a
run needs."""

import collections

import numpy as np

from . import _clpt
from .errors import ClptError

_UNIX = np.datetime64("1970-01-01T00:00:00", "ns")


def _attr(name, value):
    """(name, values, dtype) of an attribute; ``None`` for types the reader ignores."""
    if isinstance(value, (str, bytes)):
        return (name, value.decode() if isinstance(value, bytes) else value, "str")
    arr = np.atleast_1d(np.asarray(value))
    if arr.dtype.kind in "iuf" and arr.ndim == 1:
        return (name, [float(x) for x in arr], arr.dtype.name)
    return None


def _is_time(var):
    return np.issubdtype(var.dtype, np.datetime64)


#: How many of the hyperslabs read a model from xarray remembers (``ModelFlow.reads``).
READS_KEPT = 10_000


class ModelFlow:
    """An ocean model the engine can use as ``F_M`` (or as the bias): give it to
    :func:`clpt.simulate` and the other functions as ``models={name: flow}``,
    where the scenario's ``model_flow`` is ``{"kind": "netcdf", "path": name, ...}``."""

    def __init__(self, native, reads=None):
        self._native = native
        #: For a model from xarray: the hyperslabs read so far (the last
        #: ``READS_KEPT``), as (variable, start, count) — what was loaded
        #: (and, lazily, computed).
        self.reads = reads

    @classmethod
    def from_file(cls, path):
        """A NetCDF-3 or NetCDF-4 file (as the CLI and the app read it)."""
        return cls(_clpt.OceanModel.from_file(str(path)))

    @classmethod
    def from_xarray(cls, ds, label="xarray Dataset"):
        """A model from an ``xarray.Dataset`` as the user opened it. Values
        xarray decoded (mask and scale, datetimes) are taken as decoded; a
        dataset opened with ``mask_and_scale=False``/``decode_times=False`` is
        decoded by the reader's CF rules, as the file would be."""
        variables = []
        for name, var in ds.variables.items():
            dims = [(str(d), int(n)) for d, n in zip(var.dims, var.shape)]
            attrs = []
            if _is_time(var):
                attrs.append(("units", "seconds since 1970-01-01 00:00:00", "str"))
                attrs.append(("calendar", "standard", "str"))
                dtype = "float64"
            elif var.dtype.kind in "iuf":
                dtype = var.dtype.name
            else:
                continue
            for k, v in var.attrs.items():
                if _is_time(var) and k in ("units", "calendar"):
                    continue
                a = _attr(str(k), v)
                if a is not None:
                    attrs.append(a)
            variables.append((str(name), dims, dtype, attrs))

        reads = collections.deque(maxlen=READS_KEPT)

        def read(name, start, count):
            reads.append((name, tuple(start), tuple(count)))
            var = ds.variables[name]
            sel = tuple(slice(s, s + c) for s, c in zip(start, count))
            values = var[sel].values if sel else var.values
            if np.issubdtype(values.dtype, np.datetime64):
                ns = (values.astype("datetime64[ns]") - _UNIX).astype("timedelta64[ns]").astype(np.int64)
                values = ns.astype(np.float64) / 1e9
            return np.ascontiguousarray(values, dtype=np.float64).ravel()

        return cls(_clpt.OceanModel.from_arrays(variables, read, str(label)), reads)

    @property
    def label(self):
        """Where the model came from."""
        return self._native.label

    def inspect(self, u=None, v=None):
        """What the reader found: velocity variables, grid, times, layers, land (a dict)."""
        import json

        return json.loads(self._native.inspect(u, v))

    def sample(self, t_unix_s, lat_deg, lon_deg, layer="surface", u=None, v=None):
        """The velocity (east, north; m/s; NaN on land, outside the grid or its
        times) at points (s since 1970, degrees), as ``clpt flow sample``."""
        t = np.ascontiguousarray(t_unix_s, dtype=np.float64).ravel()
        la = np.ascontiguousarray(lat_deg, dtype=np.float64).ravel()
        lo = np.ascontiguousarray(lon_deg, dtype=np.float64).ravel()
        return self._native.sample(t, la, lo, layer, u, v)

    def __repr__(self):
        return f"ModelFlow({self.label!r})"


def native_models(models):
    """The native models of a ``models=`` argument (name -> ModelFlow or path)."""
    if models is None:
        return None
    out = {}
    for name, m in dict(models).items():
        if isinstance(m, ModelFlow):
            out[str(name)] = m._native
        elif isinstance(m, (str, bytes)) or hasattr(m, "__fspath__"):
            out[str(name)] = ModelFlow.from_file(m)._native
        elif hasattr(m, "variables") and hasattr(m, "dims"):
            out[str(name)] = ModelFlow.from_xarray(m)._native
        else:
            raise ClptError(f"models[{name!r}]: expected a ModelFlow, a path or an xarray Dataset, got {type(m).__name__}")
    return out
