# The process test runs the simulator without cameras (CPU is shared by parallel tests), so the
# fusion merges the lidars only.
scan_fusion:
  ros__parameters:
    use_sim_time: true
    depth_topics: []
    camera_info_topics: []
    camera_frames: []
