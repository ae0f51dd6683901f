# A typical specification for the facility (21 rules, the paper's mean and median in Table 1):
# 11 roads, 4 avoid zones and 6 speed limits. The roads form a loop around the assembly line
# (east along the south corridor, north on the east aisle, west along the north corridor, south on the
# west aisle), plus the dock front, the storage aisles, the upper corridor and the parking door.
# Speed limits overlap roads where people cross them. Headings in degrees counter-clockwise from +x.
rules:
  # roads
  - {id: south_corridor, type: two_way_road, heading_deg: 0,
     polygon: [[1.0, 17.2], [44.0, 17.2], [44.0, 20.8], [1.0, 20.8]]}
  - {id: south_corridor_east, type: one_way_road, heading_deg: 0,
     polygon: [[44.0, 17.2], [64.4, 17.2], [64.4, 23.2], [44.0, 23.2]]}
  - {id: north_corridor, type: one_way_road, heading_deg: 180,
     polygon: [[12.0, 26.8], [64.4, 26.8], [64.4, 29.8], [12.0, 29.8]]}
  - {id: west_aisle, type: one_way_road, heading_deg: 270,
     polygon: [[1.0, 21.0], [10.8, 21.0], [10.8, 41.0], [1.0, 41.0]]}
  - {id: east_aisle, type: two_way_road, heading_deg: 90,
     polygon: [[65.0, 7.0], [79.4, 7.0], [79.4, 30.0], [65.0, 30.0]]}
  - {id: dock_road, type: two_way_road, heading_deg: 0,
     polygon: [[44.0, 6.2], [79.4, 6.2], [79.4, 9.8], [44.0, 9.8]]}
  - {id: cross_aisle, type: one_way_road, heading_deg: 90,
     polygon: [[21.1, 4.2], [23.9, 4.2], [23.9, 17.0], [21.1, 17.0]]}
  - {id: rack_aisle_1, type: one_way_road, heading_deg: 0,
     polygon: [[6.0, 6.2], [38.0, 6.2], [38.0, 8.3], [6.0, 8.3]]}
  - {id: rack_aisle_2, type: one_way_road, heading_deg: 180,
     polygon: [[6.0, 9.7], [38.0, 9.7], [38.0, 11.8], [6.0, 11.8]]}
  - {id: upper_corridor, type: one_way_road, direction: [[12.0, 41.5], [65.0, 41.5]],
     polygon: [[12.0, 40.2], [65.8, 40.2], [65.8, 42.8], [12.0, 42.8]]}
  - {id: parking_door, type: two_way_road, heading_deg: 0,
     polygon: [[6.0, 37.5], [16.0, 37.5], [16.0, 41.5], [6.0, 41.5]]}
  # avoid zones
  - {id: break_1, type: avoid,
     polygon: [[66.5, 40.5], [79.5, 40.5], [79.5, 49.5], [66.5, 49.5]]}
  - {id: break_2, type: avoid,
     polygon: [[34.5, 43.5], [45.5, 43.5], [45.5, 49.5], [34.5, 49.5]]}
  - {id: dock_walkway, type: avoid,
     polygon: [[44.2, 10.0], [48.8, 10.0], [48.8, 16.8], [44.2, 16.8]]}
  - {id: press_area, type: avoid,
     polygon: [[56.0, 31.0], [63.0, 31.0], [63.0, 37.0], [56.0, 37.0]]}
  # speed limits
  - {id: docks_slow, type: speed_limit, factor: 0.5,
     polygon: [[54.0, 0.5], [79.5, 0.5], [79.5, 6.0], [54.0, 6.0]]}
  - {id: work_1_slow, type: speed_limit,
     polygon: [[20.0, 30.0], [32.0, 30.0], [32.0, 40.0], [20.0, 40.0]]}
  - {id: work_2_slow, type: speed_limit,
     polygon: [[40.0, 31.0], [52.0, 31.0], [52.0, 40.0], [40.0, 40.0]]}
  - {id: infeed_slow, type: speed_limit,
     polygon: [[13.0, 20.6], [21.0, 20.6], [21.0, 23.4], [13.0, 23.4]]}
  - {id: outfeed_slow, type: speed_limit,
     polygon: [[55.0, 26.6], [63.0, 26.6], [63.0, 29.5], [55.0, 29.5]]}
  - {id: line_west_crossing, type: speed_limit,
     polygon: [[1.0, 21.0], [11.4, 21.0], [11.4, 30.0], [1.0, 30.0]]}
