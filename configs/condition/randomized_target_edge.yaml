# randomized with the task object alone in the far band: it is drawn outside the inner +-10 cm square of its
# nominal spot (the band nominal never samples); the other objects, hues, lights and camera jitter are drawn as
# in randomized. For demonstrations aimed at the spots where the policies fail most (docs/results.md); not an evaluation condition.
name: randomized_target_edge
position_jitter: [0.15, 0.15]
min_offset: 0.10
min_offset_objects: target
workspace_x: [0.29, 0.62]
workspace_y: [-0.38, 0.12]
min_separation: 0.13
move_clearance: 0.10
hue_offset_deg: [-60.0, -30.0, 30.0, 60.0]
light_diffuse: [0.25, 0.5, 0.9, 1.15]
light_ambient: [0.05, 0.18, 0.37, 0.5]
light_azimuth_deg: [-90.0, -32.0, 32.0, 90.0]
light_elevation_deg: [25.0, 52.0]
camera_rot_deg: [-3.0, 3.0]
camera_pos: [-0.008, 0.008]
