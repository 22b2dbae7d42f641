"""Validation of velocity maps (paper section 2.7, Tables 3-6).

* :mod:`.metrics`: EPE_px / EPE_phys (Eq. 9, 10), AAE (Eq. 11), the plain
  angle between directions, MAPE, RMSE, FL outliers, low-speed filtering.
* :mod:`.sampling`: velocity rasters sampled at field points.
* :mod:`.compare`: two velocity rasters on their common valid cells, grouped
  by valid-pixel coverage (Table 5).
* :mod:`.report`: the HTML report (plots embedded) and the CSV table.
"""
