"""Sea-ice data: readers (CMEMS and other NetCDF products), the embedded scenario, per-cell features."""
