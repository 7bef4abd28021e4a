# cellguard configuration: the simulated cell with an ABB IRB 140 and the 20-spot example table.
# Units are SI (m, s, rad). Relative paths are relative to this file.

robot:
  urdf: robots/irb140.urdf
  tool_frame: tool0            # URDF link fixed to the flange
  tcp:                         # tool centre point relative to tool_frame (tool0: z along the flange axis)
    xyz: [0.0, 0.0, 0.10]
    rpy: [0.0, 0.0, 0.0]

danger_field:
  # Wire model (paper eq. 3-5): segments between consecutive frame origins from the base to the tool.
  wire_frames: [base_link, link_1, link_2, link_3, link_4, link_5, link_6, tcp]
  skip_coincident: true        # drop link_5 (same origin as link_4 on the IRB 140) and other coincident pairs
  default_radius: 0.05         # clamp radius for links without collision geometry
  static_gain: 1.0             # paper's unit constants: SDF = 1/d
  kinetic_gain: 1.0            #                         KDF = |v| (1 + cos) / d^2

detection:
  d_min: 0.20                  # readings below this (and fold-back readings) always count, at d_min
  self_margin: 0.03            # points within this of the robot's capsules are self-detections
  obstacle_tolerance: 0.01     # points within this of a known obstacle's hull belong to it

spots: spots/irb140-20.yaml

# Known obstacles as vertex lists; their convex hulls are built at load time.
obstacles:
  - name: floor
    vertices: [[-3, -3, -0.5], [3, -3, -0.5], [3, 3, -0.5], [-3, 3, -0.5],
               [-3, -3, 0.0], [3, -3, 0.0], [3, 3, 0.0], [-3, 3, 0.0]]
  - name: pick_table
    vertices: [[0.40, -0.60, 0.0], [0.80, -0.60, 0.0], [0.80, -0.20, 0.0], [0.40, -0.20, 0.0],
               [0.40, -0.60, 0.25], [0.80, -0.60, 0.25], [0.80, -0.20, 0.25], [0.40, -0.20, 0.25]]
  - name: box_table
    vertices: [[0.30, 0.25, 0.0], [0.70, 0.25, 0.0], [0.70, 0.65, 0.0], [0.30, 0.65, 0.0],
               [0.30, 0.25, 0.30], [0.70, 0.25, 0.30], [0.70, 0.65, 0.30], [0.30, 0.65, 0.30]]
