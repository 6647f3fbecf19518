"""netcatch.shoot_map: capture maps (issue 14) -- `netcatch shoot map` as a function returning tables.

    m = netcatch.shoot_map(range="4:8:3", offset="-0.6:0.6:9", height="-0.6:0.6:9", jobs=2)
    m                       # DataFrame: one row per grid point (the columns of map.csv)
    m.attrs["ranges"]       # DataFrame: one row per range (the columns of ranges.csv)
    m.attrs["timing"]       # wall time, free-flight time, summed shot time, jobs
    m.attrs["reach_m"], m.attrs["config_yaml"]

The same code as the CLI (net/shoot_map.h): at each range (m along the gun axis) the net centre's
free flight gives the aim point; a target is placed at every grid point of the plane normal to the
axis through it (offset along y_S, left of the axis; height along z_S, up), at the time the net's
centre arrives, and shot to its verdict, in `jobs` threads with the GIL released (Ctrl-C stops it).
`perturb` K > 0 shoots every point K more times (the target moved within `jitter` m, launch speeds
scaled by 1 + 1e-6 n): `capture_probability` is the captured share of the K + 1 shots, `flips` says
whether they disagreed.

range, offset, height: "LO:HI:N", one number, or (lo, hi, n). config, overrides and **kwargs as for
netcatch.shoot. Bad input raises netcatch.ConfigError naming the argument ("range", "offset",
"height") or the key, before any shot is run: a grid with no points or reversed bounds, a range the
net's centre does not reach within `duration`.

Columns (units in the names; `outcome` is a word: captured | grazed | missed; first_contact_s and
enclosure_depth_m are NaN without contact; contact_held and flips are booleans): see README
"Capture maps".
"""
from __future__ import annotations

from . import _core


def shoot_map(config=None, range="6", offset="0", height="0", perturb: int = 0, jitter: float = 0.01,
              jobs: int = 1, overrides=None, **kwargs):
    """Run a capture map; returns a pandas DataFrame (one row per point) with attrs ranges, timing,
    reach_m and config_yaml. See the module doc."""
    try:
        import pandas as pd
    except ImportError as e:  # pragma: no cover - pandas is in the analysis extra
        raise ImportError("netcatch.shoot_map needs pandas (pip install pandas)") from e
    r = _core._shoot_map(config, range=range, offset=offset, height=height, perturb=perturb, jitter=jitter,
                         jobs=jobs, overrides=overrides, **kwargs)
    cells = pd.DataFrame(r["cells"])
    cells.attrs["ranges"] = pd.DataFrame(r["ranges"])
    cells.attrs["timing"] = r["timing"]
    cells.attrs["reach_m"] = r["reach_m"]
    cells.attrs["shots"] = r["shots"]
    cells.attrs["config_yaml"] = r["config_yaml"]
    return cells


__all__ = ["shoot_map"]
