# Start-pose scenarios for Berth episodes (read by berth::sim::loadScenarios).
#
# Format: one top-level map `scenarios:`; each entry is   name: {x: [min, max], y: [min, max],
# psi_deg: [min, max], description: "..."}   — world frame `map` (x east, y north), metres,
# heading in DEGREES counter-clockwise from +x. Starts are drawn uniformly from the box and
# redrawn (deterministically, from the episode seed) while the hull would touch a wall.
# Unknown keys are errors. The dock is centred at (10, -5) and opens towards -x.
scenarios:
  front:
    description: "open water in front of the berth (paper Scenario 1)"
    x: [4.0, 8.0]
    y: [-7.0, -3.0]
    psi_deg: [-45.0, 45.0]
  side:
    description: "north of the berth, beside its side wall (paper Scenario 2)"
    x: [8.0, 12.0]
    y: [-2.0, 1.0]
    psi_deg: [-90.0, 0.0]
  side_south:
    description: "south of the berth, the mirror of side"
    x: [8.0, 12.0]
    y: [-11.0, -8.0]
    psi_deg: [0.0, 90.0]
  behind:
    description: "beyond the back wall, dock seen from behind (paper Scenario 3)"
    x: [14.0, 17.0]
    y: [-8.0, -2.0]
    psi_deg: [-180.0, 180.0]
  basin:
    description: "the marina world's basin, west of its row of slips (world marina, issue #14)"
    x: [4.0, 11.0]
    y: [-14.0, 6.0]
    psi_deg: [-180.0, 180.0]
  south_basin:
    description: "the marina world's basin north of its south quay, before the alongside berth A1 (world marina)"
    x: [5.0, 13.0]
    y: [-16.0, -11.0]
    psi_deg: [-180.0, 180.0]
