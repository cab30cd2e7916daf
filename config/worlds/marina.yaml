# A marina (docs/worlds.md): a quay running north-south with its face at x = 20 m, a row of six
# slips on shared finger piers (widths 3.0, 3.5 and 4.2 m between the piers' centre lines; lengths
# 4.0 and 5.5 m: a slip is as long as the shorter of its two piers), two of them occupied by
# moored boats, and, along a second quay whose face is at y = -20 m, a stretch for alongside berthing between two moored boats. The basin west of
# the slips and north of the second quay is open water.
# Poses are [x (m), y (m), heading (deg)]. A slip's heading is that of a vessel berthed in it
# (bow towards the quay); the slip opens against it. Berths here own no walls: the piers and the
# quays are structures. As in the paper's slip, a slip's centre lies 5 cm behind the middle of its
# piers (the back wall's face is length/2 - 0.05 m ahead of it: here the quay face).
description: a quay with six slips of three sizes (two occupied) and an alongside stretch between moored boats
target: S1
berths:
  - {id: S1, type: slip, pose: [18.05, 6.25, 0.0], length: 4, width: 3.5, walls: []}
  - {id: S2, type: slip, pose: [18.05, 3, 0.0], length: 4, width: 3, walls: []}
  - {id: S3, type: slip, pose: [17.3, -0.6, 0.0], length: 5.5, width: 4.2, walls: []}
  - {id: S4, type: slip, pose: [18.05, -4.45, 0.0], length: 4, width: 3.5, walls: []}
  - {id: S5, type: slip, pose: [18.05, -7.7, 0.0], length: 4, width: 3, walls: []}
  - {id: S6, type: slip, pose: [17.3, -11.3, 0.0], length: 5.5, width: 4.2, walls: []}
  - {id: A1, type: alongside, pose: [12.0, -19.0, 0.0], entry_distance: 0.0}  # centre 1 m off the quay face (hull 0.5 m), mid-gap
structures:
  - {id: quay_east, pose: [20.15, -6.0, 90.0], length: 28.6, thickness: 0.3}   # y from 8.3 to -20.3
  - {id: quay_south, pose: [9.0, -20.15, 0.0], length: 22.0, thickness: 0.3}  # x from -2 to 20
  - {id: pier0, pose: [18, 8, 0.0], length: 4, thickness: 0.2}
  - {id: pier1, pose: [18, 4.5, 0.0], length: 4, thickness: 0.2}
  - {id: pier2, pose: [17.25, 1.5, 0.0], length: 5.5, thickness: 0.2}
  - {id: pier3, pose: [17.25, -2.7, 0.0], length: 5.5, thickness: 0.2}
  - {id: pier4, pose: [18, -6.2, 0.0], length: 4, thickness: 0.2}
  - {id: pier5, pose: [17.25, -9.2, 0.0], length: 5.5, thickness: 0.2}
  - {id: pier6, pose: [17.25, -13.4, 0.0], length: 5.5, thickness: 0.2}
boats:
  - {id: moored_S3, pose: [17.95, -0.6, 0.0], length: 3.5, beam: 1.4, berth: S3}
  - {id: moored_S4, pose: [18.2, -4.45, 180.0], length: 3.0, beam: 1.2, berth: S4}
  - {id: moored_west, pose: [7.75, -19.3, 0.0], length: 3.5, beam: 1.2}   # alongside, before the gap
  - {id: moored_east, pose: [16.25, -19.3, 180.0], length: 3.5, beam: 1.2}  # alongside, after it
