processing: {cut_frame_left: 2, cut_frame_right: null}
output: {folder: out, tracks_postfix: ''}
extraction:
  stabilize: true
  min_track_length: 3
  dimension_estimation: {gsd: 0.028, tau_c: {0: 0.3, -1: 0.5}}
stabilo: {detector_name: orb, max_features: 2000, ransac_method: 39, filter_ratio: 0.9, mask_use: true}
tracker:
  active: bytetrack
  botsort: {track_high_thresh: 0.5, gmc_method: none, with_reid: false}
  bytetrack: {track_buffer: 30}
ultralytics: {imgsz: 1920, conf: 0.25, classes: [0, 1, 2]}
visualization: {viz_mode: [0, 1], speed_unit: km/h}
georef:
  transformation: {source_crs: epsg:4326, target_crs: epsg:5186, cutout_width_px: ~}
  filtering: {filter_type: savgol, kernel_size: 14}
  processing: {ref_frame: 0, geo_source: text-file}
input: {anything: goes}
