# A tiny rule set for the tiny world (12 x 8 m, a central block): small enough for fast tests of the
# planner, the learner and the simulation. One one-way road below the block (eastbound), one two-way
# road above it, an avoid zone on the walkway near the assembly line, a speed limit at the east dock.
rules:
  - id: south_road
    type: one_way_road
    polygon: [[2.5, 0.5], [9.5, 0.5], [9.5, 2.5], [2.5, 2.5]]
    heading_deg: 0
  - id: north_road
    type: two_way_road
    polygon: [[2.5, 5.5], [9.0, 5.5], [9.0, 7.5], [2.5, 7.5]]
    direction: [[2.5, 6.5], [9.0, 6.5]]
  - id: walkway_avoid
    type: avoid
    polygon: [[7.0, 0.3], [8.0, 0.3], [8.0, 2.0], [7.0, 2.0]]
  - id: dock_slow
    type: speed_limit
    polygon: [[9.5, 0.5], [11.5, 0.5], [11.5, 5.5], [9.5, 5.5]]
    factor: 0.5
