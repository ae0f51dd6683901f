# A small specification for the facility (10 rules, like the smallest in the paper's Table 1): a
# counter-clockwise loop of roads around the assembly line, a two-way road in front of the docks, two
# avoid zones and three speed limits. Headings in degrees counter-clockwise from +x (0 = east).
rules:
  - {id: south_corridor, type: two_way_road, heading_deg: 0,
     polygon: [[1.0, 17.2], [44.0, 17.2], [44.0, 20.8], [1.0, 20.8]]}
  - {id: east_aisle, type: one_way_road, heading_deg: 90,
     polygon: [[65.0, 7.0], [79.4, 7.0], [79.4, 30.0], [65.0, 30.0]]}
  - {id: north_corridor, type: one_way_road, heading_deg: 180,
     polygon: [[12.0, 26.8], [64.4, 26.8], [64.4, 29.8], [12.0, 29.8]]}
  - {id: west_aisle, type: one_way_road, direction: [[5.0, 41.0], [5.0, 21.0]],
     polygon: [[1.0, 21.0], [10.8, 21.0], [10.8, 41.0], [1.0, 41.0]]}
  - {id: dock_road, type: two_way_road, heading_deg: 0,
     polygon: [[44.0, 6.2], [79.4, 6.2], [79.4, 9.8], [44.0, 9.8]]}
  - {id: break_1, type: avoid,
     polygon: [[66.5, 40.5], [79.5, 40.5], [79.5, 49.5], [66.5, 49.5]]}
  - {id: work_2_benches, type: avoid,
     polygon: [[40.5, 32.5], [51.5, 32.5], [51.5, 38.5], [40.5, 38.5]]}
  - {id: docks_slow, type: speed_limit, factor: 0.5,
     polygon: [[54.0, 0.5], [79.5, 0.5], [79.5, 6.0], [54.0, 6.0]]}
  - {id: work_1_slow, type: speed_limit,
     polygon: [[20.0, 30.0], [32.0, 30.0], [32.0, 40.0], [20.0, 40.0]]}
  - {id: outfeed_slow, type: speed_limit,
     polygon: [[55.0, 26.6], [63.0, 26.6], [63.0, 29.5], [55.0, 29.5]]}
