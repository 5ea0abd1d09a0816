frame_rate: 1e300
track_buffer: 30
