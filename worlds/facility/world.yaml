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
    name: Robot parking and charging
    kind: robot_parking_charging
    polygon: [[1.0, 42.0], [10.0, 42.0], [10.0, 49.0], [1.0, 49.0]]
    poi: [5.5, 45.5]
    endpoint: true
  # storage racks
  - id: storage_a
    name: Storage A
    kind: storage
    polygon: [[6.0, 4.0], [21.0, 4.0], [21.0, 17.0], [6.0, 17.0]]
    poi: [13.5, 7.25]
    endpoint: true
  - id: storage_b
    name: Storage B
    kind: storage
    polygon: [[24.0, 4.0], [38.0, 4.0], [38.0, 17.0], [24.0, 17.0]]
    poi: [31.0, 10.75]
    endpoint: true
  # loading docks on the south wall
  - id: dock_1
    name: Loading dock 1
    kind: loading_dock
    polygon: [[54.0, 0.5], [65.4, 0.5], [65.4, 6.0], [54.0, 6.0]]
    poi: [59.5, 3.0]
    endpoint: true
  - id: dock_2
    name: Loading dock 2
    kind: loading_dock
    polygon: [[66.6, 0.5], [79.5, 0.5], [79.5, 6.0], [66.6, 6.0]]
    poi: [73.0, 3.0]
    endpoint: true
  # the assembly line: robots may never cross it; its infeed and outfeed stations are endpoints
  - id: assembly_line
    name: Assembly line
    kind: assembly_line
    polygon: [[11.5, 23.5], [64.5, 23.5], [64.5, 26.5], [11.5, 26.5]]
    poi: [30.0, 24.0]
    impassable: true
  - id: line_infeed
    name: Assembly line infeed
    kind: assembly_line
    polygon: [[13.0, 20.6], [21.0, 20.6], [21.0, 23.4], [13.0, 23.4]]
    poi: [17.0, 22.0]
    endpoint: true
  - id: line_outfeed
    name: Assembly line outfeed
    kind: assembly_line
    polygon: [[55.0, 26.6], [63.0, 26.6], [63.0, 29.5], [55.0, 29.5]]
    poi: [59.0, 28.0]
    endpoint: true
  # human work areas
  - id: work_1
    name: Work area 1
    kind: human_work_area
    polygon: [[20.0, 30.0], [32.0, 30.0], [32.0, 40.0], [20.0, 40.0]]
    poi: [26.0, 34.75]
    endpoint: true
  - id: work_2
    name: Work area 2
    kind: human_work_area
    polygon: [[40.0, 31.0], [52.0, 31.0], [52.0, 40.0], [40.0, 40.0]]
    poi: [46.0, 35.5]
    endpoint: true
  # human break rooms (no task endpoints)
  - id: break_1
    name: Break room 1
    kind: human_break_area
    polygon: [[66.5, 40.5], [79.5, 40.5], [79.5, 49.5], [66.5, 49.5]]
    poi: [73.0, 45.0]
  - id: break_2
    name: Break room 2
    kind: human_break_area
    polygon: [[34.5, 43.5], [45.5, 43.5], [45.5, 49.5], [34.5, 49.5]]
    poi: [40.0, 46.5]
  # corridors of high pedestrian traffic
  - id: corridor_south
    name: South corridor
    kind: high_pedestrian_traffic
    polygon: [[0.5, 17.0], [44.0, 17.0], [44.0, 20.5], [0.5, 20.5]]
    poi: [22.5, 18.75]
  - id: corridor_north
    name: North corridor
    kind: high_pedestrian_traffic
    polygon: [[11.6, 26.6], [54.5, 26.6], [54.5, 29.5], [11.6, 29.5]]
    poi: [33.0, 28.0]
  - id: dock_walkway
    name: Dock walkway
    kind: high_pedestrian_traffic
    polygon: [[44.0, 4.5], [49.0, 4.5], [49.0, 17.0], [44.0, 17.0]]
    poi: [46.5, 10.0]
