"""QGIS-free numeric engine of RiverFlow.

One sub-package per pipeline stage (georeference, synthetic, reference_flow,
patches, velocity, validation, discharge) plus shared raster I/O
(:mod:`.geotiff`). Nothing here imports ``qgis``; everything is tested on plain
arrays and files. The Processing algorithms in ``processing_provider`` are a
thin skin over this package.
"""
