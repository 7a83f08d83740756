# Held-out distribution for generalization: hues and light settings that `nominal` never samples,
# positions +-15 cm (still inside the reachable workspace).
name: randomized
position_jitter: [0.15, 0.15]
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
