"""MF-RAFT: the multi-frame RAFT of the paper (section 2.3, Figure 3), in torch.

QGIS-free. torch is imported by the modules below, so import them only where
torch is wanted (the Processing algorithms do it inside ``run``):

* :mod:`.encoders`     feature encoder (shared over frames) and context encoder
* :mod:`.fuse_gru`     the Fuse-GRU of Figure 3: fuses per-frame features before correlation
* :mod:`.correlation`  all-pairs correlation pyramid and its lookup
* :mod:`.update`       motion encoder, recurrent update, flow head, convex upsampling mask
* :mod:`.mfraft`       the network, :func:`~.mfraft.build_mfraft`, ``CONFIGS``
* :mod:`.weights`      safetensors weights with metadata, no pickle anywhere
* :mod:`.inference`    :func:`~.inference.predict_flow` on numpy frames
* :mod:`.loss`         masked sequence loss; EPE, AAE (Eq. 11), FL metrics
* :mod:`.dataset`      streaming torch Dataset over patch folders, domain randomisation
* :mod:`.training`     :func:`~.training.train` (single process or torchrun)
* :mod:`.train`        the command line (``python3 -m riverflow.models.train``)
"""
