"""Surface velocity from a frame stack: windows over time, tiles in space, methods.

``run.estimate_velocity`` is the entry point; the modules are the stages:

* ``options``    :class:`VelocityOptions`, every setting of the stage and the toolbox enums, once
* ``methods``    the :class:`FlowMethod` interface and registry (LSPIV, Farneback, DIS here;
                 MF-RAFT and RAFT are registered by ``models.flow_methods``)
* ``windows``    which stack frames form each time window, the robust average
                 over windows, and pixels to m/s (paper Eq. 3 / Eq. 10)
* ``tiling``     overlapping tiles of the network input size, blended seamlessly
* ``preprocess`` background (temporal median) removal, local contrast normalisation
* ``lspiv``      FFT cross-correlation on interrogation windows (LSPIV)
* ``classical``  OpenCV Farneback and DIS optical flow
* ``water_mask`` the MASK polygons on the stack grid
* ``vectors``    arrow points on a regular grid inside the water
"""
