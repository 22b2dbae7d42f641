"""Cross-section discharge from a surface-velocity raster (velocity-area method).

* :mod:`.bed`: the bed profile along a section (survey points, a station/elevation
  table or a DEM);
* :mod:`.sections`: stations along the line, surface velocity normal to it,
  gap filling with a depth power law, mid-section integration (ISO 748);
* :mod:`.uncertainty`: Monte Carlo interval over the index alpha and ``speed_std``;
* :mod:`.report`: the HTML report with the profile plot.
"""
