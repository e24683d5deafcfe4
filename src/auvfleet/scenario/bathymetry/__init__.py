"""Real bathymetry: seabed heights on the local grid from a NetCDF or GeoTIFF file.

:func:`read_bathymetry` resamples a gridded elevation (GEBCO, ETOPO, SRTM15+, EMODnet
exports, a GeoTIFF in any CRS) onto the nodes of a geo scenario's local ENU grid and maps
it to the scenario's heights: z = z_surface + elevation, with land (elevation ≥ 0) put at
the surface and anything deeper than the domain's floor put on the floor.

:func:`write_gebco_netcdf` writes a grid in the GEBCO layout, the layout the shipped
scenarios use.

Every problem with a file raises :class:`BathymetryError`, one line naming the file and the
problem; problems with the caller's arguments (a grid that is not increasing, ...) raise a
plain :class:`ValueError`.
"""

from auvfleet.scenario.bathymetry.gebco_writer import write_gebco_netcdf
from auvfleet.scenario.bathymetry.read import GEOTIFF_SUFFIXES, NETCDF_SUFFIXES, read_bathymetry
from auvfleet.scenario.bathymetry.sampling import BathymetryError

__all__ = [
    "GEOTIFF_SUFFIXES",
    "NETCDF_SUFFIXES",
    "BathymetryError",
    "read_bathymetry",
    "write_gebco_netcdf",
]
