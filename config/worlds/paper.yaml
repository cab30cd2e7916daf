# The paper's world: one U-shaped slip in open water (berth_sim's default; docs/worlds.md).
# Poses are [x (m), y (m), heading (deg)]; a slip's heading is that of a vessel berthed in it,
# and the slip opens against it (this one towards -x).
description: the paper's U-shaped slip, 4 m long and 3.5 m wide, alone in open water
berths:
  - id: paper
    type: slip
    pose: [10.0, -5.0, 0.0]
    length: 4.0          # side walls (m)
    width: 3.5           # between the side walls' centre lines (m)
    back_offset: 2.0     # centre to the back wall's centre line (m)
    thickness: 0.1       # m
    entry_distance: 2.0  # centre to the entry point in front of the open face (m)
