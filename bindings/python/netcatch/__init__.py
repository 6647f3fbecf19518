"""netcatch: headless simulator of drone-on-drone net capture, for Python analysis.

The package has two layers:

* the compiled core, the private submodule ``netcatch._core`` (pybind11, the same C++ code as the
  ``netcatch`` CLI); every public name of it is re-exported here: ``net_shot``, ``shoot``, ``run``,
  ``batch``, ``PursuitSim`` (a trial stepped from Python, with a Python estimator plugged in if
  wanted), ``defaults``, ``describe``, ``resolve_config``, ``EnvelopeTable``, ``EnvelopeBuildPlan``,
  ``ValidationPlan``, ``ConfigError`` (and the vision functions when render/ was built);
* pure-Python modules on top:

  ``load_run(DIR)``, ``load_batch(DIR)``, ``load_shot(DIR)``, ``load(DIR)``
      the folders written by ``netcatch run`` / ``batch`` / ``net`` / ``shoot`` as pandas DataFrames
      with their units (``netcatch.tables``; needs pandas);
  ``netcatch.plots``
      matplotlib figures of those folders (needs matplotlib);
  ``shoot_map(config, range="4:8:3", offset="-0.6:0.6:9", height=..., jobs=2)``
      capture maps (``netcatch shoot map``) as a DataFrame (``netcatch.maps``; needs pandas);
  ``sweep(scenario, grid={...}, trials=N, seed=..., client=None)``, ``load_sweep(DIR)``
      seeded trials over a grid of config values on Dask distributed, as tidy tables with Wilson
      intervals, written as Parquet (``netcatch.sweeps``; needs pandas, dask[distributed], pyarrow).
  ``envelope_build(config, overrides, out, client="cxx")``, ``envelope_validate(..., client="cxx")``
      the envelope table build and its validation in this process as the CLI does, or on the same
      Dask engine as ``sweep`` (``client=None``, a Client, an address, ``"serial"``) with the same
      table bytes and draws (``netcatch.envelopes``);

pandas and matplotlib are imported only when those functions are used, so ``import netcatch``
needs numpy alone. ``python -m netcatch ARGS`` runs the netcatch command-line program
(``netcatch.__main__``).
"""
import importlib.util as _ilu
import os as _os
import pathlib as _pathlib

# An installed wheel carries the data folder (scenarios, net parameter sets) as netcatch/data beside
# the compiled core (for `pip install -e .` too, where this file stays in the source tree); the core
# finds it through NETCATCH_DATA_DIR, set here before it loads. A build tree has no such folder: the
# core uses the source tree's data/ recorded at build time.
_spec = _ilu.find_spec(__name__ + "._core")
_DATA = _pathlib.Path(_spec.origin).resolve().parent / "data" if _spec and _spec.origin else None
if _DATA is not None and _DATA.is_dir() and not _os.environ.get("NETCATCH_DATA_DIR"):
    _os.environ["NETCATCH_DATA_DIR"] = str(_DATA)

from . import _core  # noqa: E402
from ._core import *  # noqa: F401,F403  (the compiled API, re-exported)
from ._core import ConfigError, __version__  # noqa: F401
from .envelopes import envelope_build, envelope_validate  # noqa: F401,E402  (numpy only; Dask when asked)

# The exception is defined in the compiled module; it is raised and caught as netcatch.ConfigError.
ConfigError.__module__ = "netcatch"

_LAZY = {
    "load_run": "tables",
    "load_batch": "tables",
    "load_shot": "tables",
    "load": "tables",
    "UNITS": "tables",
    "sweep": "sweeps",
    "load_sweep": "sweeps",
    "shoot_map": "maps",
    "maps": None,
    "tables": None,
    "sweeps": None,
    "envelopes": None,
    "plots": None,
}


def __getattr__(name):
    """Lazy attributes: the table loaders (pandas) and plots (matplotlib) load on first use."""
    if name not in _LAZY:
        raise AttributeError(f"module 'netcatch' has no attribute {name!r}")
    import importlib

    module = importlib.import_module("." + (_LAZY[name] or name), __name__)
    value = module if _LAZY[name] is None else getattr(module, name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY))
