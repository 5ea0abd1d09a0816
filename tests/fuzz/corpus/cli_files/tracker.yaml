tracker_type: bytetrack
track_high_thresh: 0.6
track_buffer: 60
fuse_score: true
gmc_method: sparseOptFlow
with_reid: False
