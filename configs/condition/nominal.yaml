# The training distribution. Bands are flat lists [lo1, hi1, lo2, hi2, ...] (a union of intervals).
name: nominal
position_jitter: [0.10, 0.10]      # x, y half-ranges (m) around each object's nominal spot
workspace_x: [0.29, 0.62]          # every object centre stays reachable by the right hand (m)
workspace_y: [-0.38, 0.12]
min_separation: 0.13               # object centres at least this far apart (m)
move_clearance: 0.10               # the cup's goal 0.16 m left / the box's 0.16 m right stays free (m)
hue_offset_deg: [-30.0, 30.0]      # hue rotation of each object's nominal colour
light_diffuse: [0.55, 0.85]        # key light intensity
light_ambient: [0.2, 0.35]
light_azimuth_deg: [-30.0, 30.0]   # 0 = from behind the robot; + = from its left
light_elevation_deg: [55.0, 80.0]
camera_rot_deg: [-2.0, 2.0]        # per camera axis
camera_pos: [-0.005, 0.005]        # per camera axis (m)
