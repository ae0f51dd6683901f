# A large specification for the facility (38 rules, the largest in the paper's Table 1): 24 roads
# (7 two-way), 3 avoid zones and 11 speed limits, about 80 constraints. Roads overlap (the east return
# lane lies inside the east aisle, the outfeed road inside the north corridor), as users' roads do.
# Headings in degrees counter-clockwise from +x.
rules:
  # roads: the loop around the assembly line
  - {id: south_corridor, type: two_way_road, heading_deg: 0,
     polygon: [[1.0, 17.2], [44.0, 17.2], [44.0, 20.8], [1.0, 20.8]]}
  - {id: south_corridor_east, type: one_way_road, heading_deg: 0,
     polygon: [[44.0, 17.2], [64.4, 17.2], [64.4, 23.2], [44.0, 23.2]]}
  - {id: north_corridor, type: two_way_road, heading_deg: 180,
     polygon: [[12.0, 26.7], [64.4, 26.7], [64.4, 30.0], [12.0, 30.0]]}
  - {id: west_aisle, type: two_way_road, heading_deg: 270,
     polygon: [[1.0, 21.0], [10.8, 21.0], [10.8, 41.0], [1.0, 41.0]]}
  - {id: east_aisle, type: two_way_road, heading_deg: 90,
     polygon: [[65.0, 7.0], [79.4, 7.0], [79.4, 30.0], [65.0, 30.0]]}
  - {id: east_return, type: one_way_road, heading_deg: 270,
     polygon: [[76.0, 6.5], [79.4, 6.5], [79.4, 39.6], [76.0, 39.6]]}
  - {id: outfeed_road, type: one_way_road, heading_deg: 0,
     polygon: [[55.0, 27.0], [64.4, 27.0], [64.4, 29.6], [55.0, 29.6]]}
  # roads: docks and storage
  - {id: dock_road, type: two_way_road, heading_deg: 0,
     polygon: [[44.0, 6.2], [79.4, 6.2], [79.4, 9.8], [44.0, 9.8]]}
  - {id: south_strip, type: two_way_road, heading_deg: 180,
     polygon: [[1.0, 0.6], [40.3, 0.6], [40.3, 4.8], [1.0, 4.8]]}
  - {id: office_link, type: one_way_road, heading_deg: 90,
     polygon: [[38.2, 0.6], [40.3, 0.6], [40.3, 17.0], [38.2, 17.0]]}
  - {id: cross_aisle, type: one_way_road, heading_deg: 270,
     polygon: [[21.1, 4.2], [23.9, 4.2], [23.9, 17.0], [21.1, 17.0]]}
  - {id: rack_aisle_a1, type: one_way_road, heading_deg: 0,
     polygon: [[6.0, 6.2], [21.0, 6.2], [21.0, 8.3], [6.0, 8.3]]}
  - {id: rack_aisle_a2, type: one_way_road, heading_deg: 180,
     polygon: [[6.0, 9.7], [21.0, 9.7], [21.0, 11.8], [6.0, 11.8]]}
  - {id: rack_aisle_a3, type: one_way_road, heading_deg: 0,
     polygon: [[6.0, 13.2], [21.0, 13.2], [21.0, 15.3], [6.0, 15.3]]}
  - {id: rack_aisle_b1, type: one_way_road, heading_deg: 180,
     polygon: [[24.0, 6.2], [38.0, 6.2], [38.0, 8.3], [24.0, 8.3]]}
  - {id: rack_aisle_b2, type: one_way_road, heading_deg: 0,
     polygon: [[24.0, 9.7], [38.0, 9.7], [38.0, 11.8], [24.0, 11.8]]}
  - {id: rack_aisle_b3, type: one_way_road, heading_deg: 180,
     polygon: [[24.0, 13.2], [38.0, 13.2], [38.0, 15.3], [24.0, 15.3]]}
  # roads: the upper half
  - {id: upper_corridor, type: two_way_road, direction: [[12.0, 41.5], [65.0, 41.5]],
     polygon: [[12.0, 40.1], [65.8, 40.1], [65.8, 42.9], [12.0, 42.9]]}
  - {id: parking_door, type: one_way_road, heading_deg: 0,
     polygon: [[6.0, 37.5], [16.0, 37.5], [16.0, 41.5], [6.0, 41.5]]}
  - {id: work_link, type: one_way_road, heading_deg: 90,
     polygon: [[32.2, 31.2], [39.8, 31.2], [39.8, 40.0], [32.2, 40.0]]}
  - {id: machine_aisle, type: one_way_road, heading_deg: 270,
     polygon: [[52.2, 30.2], [56.8, 30.2], [56.8, 40.0], [52.2, 40.0]]}
  - {id: machine_east_aisle, type: one_way_road, heading_deg: 90,
     polygon: [[62.2, 30.2], [65.8, 30.2], [65.8, 40.0], [62.2, 40.0]]}
  - {id: top_west, type: one_way_road, heading_deg: 180,
     polygon: [[12.0, 43.5], [33.8, 43.5], [33.8, 49.4], [12.0, 49.4]]}
  - {id: top_east, type: one_way_road, heading_deg: 0,
     polygon: [[46.2, 43.5], [65.8, 43.5], [65.8, 49.4], [46.2, 49.4]]}
  # avoid zones
  - {id: break_1, type: avoid,
     polygon: [[66.5, 40.5], [79.5, 40.5], [79.5, 49.5], [66.5, 49.5]]}
  - {id: break_2, type: avoid,
     polygon: [[34.5, 43.5], [45.5, 43.5], [45.5, 49.5], [34.5, 49.5]]}
  - {id: dock_walkway, type: avoid,
     polygon: [[44.2, 10.0], [48.8, 10.0], [48.8, 16.8], [44.2, 16.8]]}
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
  - {id: line_east_crossing, type: speed_limit,
     polygon: [[64.6, 20.0], [70.0, 20.0], [70.0, 30.0], [64.6, 30.0]]}
  - {id: parking_slow, type: speed_limit, factor: 0.4,
     polygon: [[1.0, 42.0], [10.0, 42.0], [10.0, 49.0], [1.0, 49.0]]}
  - {id: storage_a_slow, type: speed_limit,
     polygon: [[6.0, 4.0], [21.0, 4.0], [21.0, 17.0], [6.0, 17.0]]}
  - {id: press_slow, type: speed_limit,
     polygon: [[56.0, 31.0], [63.0, 31.0], [63.0, 37.0], [56.0, 37.0]]}
  - {id: office_front_slow, type: speed_limit,
     polygon: [[38.0, 0.5], [44.0, 0.5], [44.0, 6.0], [38.0, 6.0]]}
