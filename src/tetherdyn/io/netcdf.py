"""netCDF-4 files through xarray, without loading dask (start-up time, issue 16).

Whenever dask is installed, xarray imports ``dask.array`` as soon as it makes a variable, to
ask whether the data is a dask array, and before a write asks dask which scheduler is active
(importing ``distributed``): about 1 s of a command's start-up, for nothing, since tetherdyn's
datasets hold numpy arrays. So:

- importing this module gives xarray a record of dask (:class:`_DaskOnDemand`) that answers
  the question without importing ``dask.array``: nothing can be a dask array before
  ``dask.array`` is imported, and once it is, the record gives its ``Array`` type;
- :func:`write` goes through xarray's netCDF4 store with the netCDF4 library's lock (the
  scheduler question only picks a lock for dask-chunked data). Its files are those of
  ``Dataset.to_netcdf(engine="netcdf4")``
  (``tests/io/test_results_io.py::test_netcdf_write_matches_to_netcdf``).
"""
from __future__ import annotations

import sys
from pathlib import Path

import xarray as xr
from xarray.backends.netCDF4_ import NETCDF4_PYTHON_LOCK
from xarray.namedarray import pycompat


class _DaskOnDemand:
    """xarray's ``DuckArrayModule`` of dask (``xarray.namedarray.pycompat``), looked up when
    asked: ``type`` is ``(dask.array.Array,)`` once ``dask.array`` is imported, else ``()``."""

    @property
    def type(self) -> tuple:
        array = getattr(sys.modules.get("dask.array"), "Array", None)
        return () if array is None else (array,)

    @property
    def module(self):
        try:
            import dask  # noqa: PLC0415 (asked for by xarray only when it works with dask)
        except ImportError:
            return None
        return dask

    @property
    def available(self) -> bool:
        return self.module is not None

    @property
    def version(self):
        return pycompat.Version(self.module.__version__ if self.available else "0.0.0")


# xarray keeps one such record per duck-array library, made on first use; if a later xarray
# drops this cache, it imports dask.array again (slower, still correct)
getattr(pycompat, "_cached_duck_array_modules", {}).setdefault("dask", _DaskOnDemand())


def write(ds: xr.Dataset, path: Path) -> None:
    """``ds`` as a netCDF-4 file at ``path`` (created or replaced)."""
    store = xr.backends.NetCDF4DataStore.open(str(path), mode="w", format="NETCDF4",
                                              lock=NETCDF4_PYTHON_LOCK)
    try:
        ds.dump_to_store(store)
    finally:
        store.close()


def load(path: Path) -> xr.Dataset:
    """The netCDF file at ``path`` read fully into memory (the file is closed on return)."""
    return xr.load_dataset(path, engine="netcdf4")
