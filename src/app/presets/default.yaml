# geotrack preset "default": the built-in configuration, the values of the paper (Fonod et al.,
# TR-C 2025) and of the authors' published pipeline, written out in full with geo-trax's key
# names. Every command that takes a configuration reads it with `-c default` (the same as no
# -c at all); `geotrack config copy default` puts an editable copy here as default_copy.yaml.
# Keys absent from a file keep these values; unknown keys are errors naming file, line and key.
#
# Differs from default:
#   (nothing: this is the default)

# Frames processed (0-based, inclusive); the reference frame of the stabilisation is the first.
processing:
  cut_frame_left: 0        # frames skipped at the start
  cut_frame_right: null    # last frame processed; null = to the end

# Where outputs go: a bare folder name is created beside each video, an absolute path is shared.
output:
  folder: results
  tracks_postfix: ''                   # <stem><postfix>.txt, the track file
  georeferenced_postfix: ''            # <stem><postfix>.csv, the dataset
  stab_transform_postfix: _vid_transf  # per-frame homographies to the reference frame
  geo_transform_postfix: _geo_transf   # reference frame -> orthophoto homography
  visualization_postfix: ''            # annotated videos <stem><postfix>_mode_<X>.mp4

# Extraction (geotrack extract): stabilisation, short tracks, pixel dimensions (paper §3.4, App. A).
extraction:
  model: null              # ONNX detector (YOLOv8 exported with format=onnx); null = give --detections
  stabilize: true          # register every frame and write the stabilised boxes
  save_stab: true          # write <stem>_vid_transf.txt
  min_track_length: 3      # tracks with fewer rows are dropped (rows)
  interpolate: false       # fill track gaps linearly (adds the is_interp column)
  dimension_estimation:    # the azimuth filter (paper Appendix A)
    gsd: 0.02725           # ground sample distance (m/px) at 140-150 m, 4K
    eps: 4                 # boxes closer than this to a frame edge are not used (px)
    r0: 1.25               # displacement needed before an azimuth is computed (m)
    theta_bar: 15          # a pass within this of a cardinal direction counts as parallel (deg)
    tau_c:                 # minimum length/width ratio per class for stationary vehicles
      0: 1.83              # car
      1: 2.85              # bus
      2: 1.7               # truck
      3: 1.8               # motorcycle
      -1: 1.7              # any other class

# Frame registration for the stabilisation (paper §3.4.2: ORB + brute force + MAGSAC++).
stabilo:
  clahe: false                  # contrast equalisation before feature detection
  downsample_ratio: 0.5         # frames are resized by this before detection, (0, 1]
  detector_name: orb            # orb, sift, rsift, brisk, kaze, akaze
  max_features: 2000            # keypoints per frame K
  ref_multiplier: 2             # the reference frame gets ref_multiplier * K keypoints
  sift_enable_precise_upscale: false
  matcher_name: bf              # bf, flann, or simd (geotrack's exact SIMD matcher)
  estimator: opencv             # geotrack key: opencv (cv::findHomography) or geotrack (own MAGSAC++)
  orb_impl: automatic           # geotrack key: geotrack (own ORB, cv::ORB's output bit for bit), opencv, or
                                #   automatic (geotrack where the CPU has AVX2)
  matcher_impl: automatic       # geotrack key: what runs bf: geotrack (own k-NN, the same matches), opencv,
                                #   or automatic (geotrack where the CPU has AVX2)
  filter_type: ratio            # none, ratio (Lowe's test) or distance
  filter_ratio: 0.9             # ratio-test threshold; lower is stricter
  transformation_type: projective
  ransac_method: 38             # OpenCV method code; 38 = USAC_MAGSAC (MAGSAC++)
  ransac_epipolar_threshold: 2  # inlier threshold (px)
  ransac_max_iter: 5000
  ransac_confidence: 0.999999
  mask_use: true                # vehicle boxes are excluded from feature detection
  mask_margin_ratio: 0.15       # ... grown by this fraction of their size

# Tracking: `active` picks one of six trackers (docs/tracking.md); the others' blocks are kept
# so that switching is one line. BoT-SORT and ByteTrack take the paper's values (Ultralytics
# 8.0.x), OC-SORT and Deep OC-SORT their papers', FastTracker and TrackTrack geo-trax 1.1's.
tracker:
  active: botsort
  botsort:                      # the paper's tracker
    tracker_type: botsort
    track_high_thresh: 0.5      # first association: score > this
    track_low_thresh: 0.1       # second association: low < score < high
    new_track_thresh: 0.6       # score needed to start a track
    track_buffer: 30            # frames a lost track is kept (at 30 fps)
    match_thresh: 0.8           # first-association cost limit, 1 - IoU * score
    fuse_score: true
    gmc_method: sparseOptFlow   # sparseOptFlow (paper), none, or registrar (reuse the stabilisation)
    with_reid: false
  bytetrack:
    tracker_type: bytetrack
    track_high_thresh: 0.5
    track_low_thresh: 0.1
    new_track_thresh: 0.6
    track_buffer: 30
    match_thresh: 0.8
    fuse_score: true
  ocsort:                       # Cao et al., CVPR 2023
    tracker_type: ocsort
    track_high_thresh: 0.6      # detections above this are associated (det_thresh)
    track_low_thresh: 0.1       # used only with use_byte
    new_track_thresh: 0         # 0: every unmatched high detection starts a track
    track_buffer: 30            # max_age (frames)
    match_thresh: 0.7           # 1 - the IoU threshold 0.3
    fuse_score: false
    delta_t: 3                  # frames back for the velocity direction (momentum)
    inertia: 0.2                # weight of the direction-consistency term
    use_byte: false
    min_hits: 3                 # geotrack key: matches before a track is reported
  deepocsort:                   # Maggiolino et al., ICIP 2023: OC-SORT + CMC + appearance
    tracker_type: deepocsort
    track_high_thresh: 0.6
    track_low_thresh: 0.1
    new_track_thresh: 0
    track_buffer: 30
    match_thresh: 0.7
    fuse_score: false
    delta_t: 3
    inertia: 0.2
    use_byte: false
    min_hits: 3
    gmc_method: registrar       # camera-motion compensation from the stabilisation
    with_reid: false            # true: embeddings per detection are required (--embeddings)
    proximity_thresh: 0         # appearance counts for pairs with IoU >= this
    appearance_thresh: -1       # ... and cosine similarity >= this
    alpha_fixed_emb: 0.95       # EMA factor of a track's embedding
  fasttrack:                    # Hashempoor and Hwang, 2025: occlusion-aware ByteTrack
    tracker_type: fasttrack
    track_high_thresh: 0.25
    track_low_thresh: 0.1
    new_track_thresh: 0.25
    track_buffer: 30
    match_thresh: 0.8
    fuse_score: true
    reset_velocity_offset_occ: 5   # at occlusion onset, velocity from this many updates back
    reset_pos_offset_occ: 3        # ... and position from this many
    enlarge_bbox_occ: 1.1          # one-shot height scale at the onset
    dampen_motion_occ: 0.5         # velocity factor per occluded frame
    active_occ_to_lost_thresh: 10  # occluded frames before the track is lost
    occ_cover_thresh: 0.7          # area fraction covered by a matched track = occluded
    occ_reappear_window: 40        # frames an occluded-then-lost track stays re-findable
    init_iou_suppress: 0.7         # no new track at this IoU with an active one
  tracktrack:                   # Shim et al., CVPR 2025
    tracker_type: tracktrack
    track_high_thresh: 0.6
    track_low_thresh: 0.25
    new_track_thresh: 0.7
    track_buffer: 30
    match_thresh: 0.7           # initial gate of the iterative assignment
    lost_match_thr: 0           # second pass for lost tracks; 0 = off
    iou_weight: 0.5
    reid_weight: 0.5            # cosine distance, or 1 - HMIoU without embeddings
    conf_weight: 0.1
    angle_weight: 0.05
    penalty_p: 0.2              # added cost of a low-score detection
    penalty_q: 0.4              # added cost of an NMS-suppressed detection
    reduce_step: 0.05           # gate reduction per assignment round
    tai_thr: 0.55               # track-aware initialisation: max IoU with tracks
    min_track_len: 3            # matches before a track is reported
    gmc_method: sparseOptFlow
    with_reid: false

# Detection (the ONNX backend; the paper's YOLOv8 at 1920 px, class-agnostic NMS).
ultralytics:
  imgsz: 1920         # square network input (px)
  conf: 0.25          # detections need score > this
  iou: 0.7            # NMS IoU threshold
  max_det: 300        # detections kept per frame
  classes: []         # [] = every class
  agnostic_nms: true

# Georeferencing (geotrack georeference; paper §3.5, §3.6).
georef:
  transformation:
    source_crs: epsg:4326     # the orthophoto's CRS (WGS84 only)
    target_crs: epsg:5186     # the local CRS of Local_X / Local_Y
    cutout_width_px: 15000    # original cut-out width for the centre-file orthophoto source (px)
  filtering:
    filter_type: gaussian     # speed smoother: gaussian or savgol
    kernel_size: 14           # Gaussian sigma / Savitzky-Golay window (frames)
    min_traj_length: 15       # vehicles with fewer rows are left out of the dataset
    visibility_margin: 4      # a box this close to a frame edge is not fully visible (px)
  processing:
    ref_frame: 0
    use_master: true          # register through the master frame
    recompute: false
    geo_source: null          # metadata-tif, text-file, center-text-file; null = auto

# Annotated videos (geotrack visualize).
visualization:
  tail_length: 30             # trail length (frames)
  line_width: 2               # box and trail stroke (px)
  viz_mode: [0]               # 0 original, 1 stabilised, 2 reference frame, 3/4 oriented boxes on 0/1
  heading_smoothing: 15       # modes 3, 4: Gaussian sigma of the heading's velocity (frames)
  heading_min_speed: 0.5      # modes 3, 4: heading held below this speed (px/frame)
  edge_clip_margin: 3         # modes 3, 4: boxes this close to an edge are cut to what is visible (px)
  edge_clip_smoothing: 5      # accepted; geotrack does not smooth the clip rectangle
  show_conf: false
  show_class_names: false
  hide_labels: false
  hide_tracks: false
  hide_speed: false
  speed_unit: km/h            # km/h or mi/h
  speed_deadzone: 1           # speeds <= this are shown as 0
  class_filter: []            # classes not drawn
