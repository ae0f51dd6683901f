# The embedded default facility: labelled areas and tasks on map.yaml (generated from layout.yaml).
# Areas follow the study's description (paper section 4.1, Fig. 3). Polygons and points of interest
# [m] are in the map frame. Tasks: every ordered pair of endpoint areas (9 endpoints, 72 tasks);
# the break rooms are no task endpoints and the assembly line is impassable.
name: facility
map: map.yaml
unknown_is_obstacle: true
areas:
  # robot parking and charging, behind the partition in the upper left
  - id: parking
    kind: robot_parking_charging
    polygon: [[1.0, 42.0], [10.0, 42.0], [10.0, 49.0], [1.0, 49.0]]
    poi: [5.5, 45.5]
    endpoint: true
  # storage racks
  - id: storage_a
    kind: storage
    polygon: [[6.0, 4.0], [21.0, 4.0], [21.0, 17.0], [6.0, 17.0]]
    poi: [13.5, 7.25]
    endpoint: true
  - id: storage_b
    kind: storage
    polygon: [[24.0, 4.0], [38.0, 4.0], [38.0, 17.0], [24.0, 17.0]]
    poi: [31.0, 10.75]
    endpoint: true
  # loading docks on the south wall
  - id: dock_1
    kind: loading_dock
    polygon: [[54.0, 0.5], [65.4, 0.5], [65.4, 6.0], [54.0, 6.0]]
    poi: [59.5, 3.0]
    endpoint: true
  - id: dock_2
    kind: loading_dock
    polygon: [[66.6, 0.5], [79.5, 0.5], [79.5, 6.0], [66.6, 6.0]]
    poi: [73.0, 3.0]
    endpoint: true
  # the assembly line: robots may never cross it; its infeed and outfeed stations are endpoints
  - id: assembly_line
    kind: assembly_line
    polygon: [[11.5, 23.5], [64.5, 23.5], [64.5, 26.5], [11.5, 26.5]]
