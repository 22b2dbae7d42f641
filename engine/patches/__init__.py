"""Training patches for MF-RAFT (paper section 2.5) and their on-disk dataset.

* :mod:`.dataset_format`: the dataset folder contract shared with the trainer.
* :mod:`.sampling`: random target points inside the water zone.
* :mod:`.extract`: rotated multi-resolution, multi-stride patch extraction.
"""
