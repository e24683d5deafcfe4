"""Ocean-current files (NetCDF) resampled onto a geo scenario's local grid.

:func:`read_current_file` reads the eastward and northward velocity of a CMEMS
(``uo``/``vo``), HYCOM (``water_u``/``water_v``) or surface-only (``ugos``/``vgos``,
``uos``/``vos``, ``u``/``v``, or any pair with the CF standard names) product and returns
it in the layout of :class:`~auvfleet.environment.currents.LayeredCurrent`: a uniform
(x, y) grid over the domain, one layer per depth level at z = z_surface − depth, and one
snapshot per file time from the mission's start on, t [s] from the mission's t = 0.

:func:`write_cmems_netcdf` writes a CF-1.8 file in the CMEMS layout, the format of the
synthetic current files shipped with built-in scenarios.

Resampling: every local node's (lat, lon) is found with :meth:`GeoFrame.to_geodetic` and
the file's field is interpolated bilinearly in its own lat/lon grid there, with one index
computation applied to every time and depth at once. Only the lat/lon block around the
domain is read from the file. Land, fill values and NaN count as no current (0 m/s).
"""

from auvfleet.scenario.current_file.cmems_writer import write_cmems_netcdf
from auvfleet.scenario.current_file.read import CurrentFileError, read_current_file

__all__ = ["CurrentFileError", "read_current_file", "write_cmems_netcdf"]
