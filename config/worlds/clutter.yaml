# The paper's slip with clutter (docs/worlds.md): a 30 m quay wall south of every start region
# and a moored 3 m x 1.2 m boat north-west of the slip, clear of the front approach box
# (x in [4, 8], y in [-7, -3]) and of the side start region.
description: the paper's slip, a quay wall to the south and a moored boat to the north-west
berths:
  - id: paper
    type: slip
    pose: [10.0, -5.0, 0.0]
    length: 4.0
    width: 3.5
    back_offset: 2.0
    thickness: 0.1
    entry_distance: 2.0
structures:
  - {id: quay, pose: [10.0, -13.0, 0.0], length: 30.0, thickness: 0.3}
boats:
  - {id: moored, pose: [2.5, -1.0, 11.459155902616466], length: 3.0, beam: 1.2}
