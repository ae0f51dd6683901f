# Floor plan of the embedded facility, the input of its map image:
#   aplnav world rasterize worlds/facility/layout.yaml -o worlds/facility/map.pgm
# An industrial facility after the study's description (paper section 4.1, Fig. 3), 80 m x 50 m:
# storage racks in the lower left, loading docks in the lower right, a 52 m assembly line across the
# middle that robots pass only at its ends, work areas and machines in the upper half, two break rooms
# behind walls, and robot parking in the upper left. Coordinates in metres, origin at the lower-left.
size: [80.0, 50.0]
resolution: 0.1
wall_thickness: 0.4
obstacles:
  # storage: four double-sided rack rows, split by a cross aisle at x 21..24
  - {name: rack_a1, rect: [6.0, 5.0, 21.0, 6.0]}
  - {name: rack_a2, rect: [6.0, 8.5, 21.0, 9.5]}
  - {name: rack_a3, rect: [6.0, 12.0, 21.0, 13.0]}
  - {name: rack_a4, rect: [6.0, 15.5, 21.0, 16.5]}
  - {name: rack_b1, rect: [24.0, 5.0, 38.0, 6.0]}
  - {name: rack_b2, rect: [24.0, 8.5, 38.0, 9.5]}
  - {name: rack_b3, rect: [24.0, 12.0, 38.0, 13.0]}
  - {name: rack_b4, rect: [24.0, 15.5, 38.0, 16.5]}
  # dock staging: pallets and a wall segment between the two docks
  - {name: pallets_1, rect: [50.0, 9.0, 53.0, 11.0]}
  - {name: pallets_2, rect: [58.0, 11.0, 61.0, 13.5]}
  - {name: pallets_3, rect: [70.0, 10.0, 73.0, 12.0]}
  - {name: dock_divider, rect: [65.5, 0.4, 66.5, 5.0]}
  - {name: shipping_office, rect: [40.5, 0.4, 43.5, 4.0]}
  # the assembly line: conveyor and its stations (the impassable area in world.yaml covers it)
  - {name: conveyor, rect: [12.0, 24.5, 64.0, 25.5]}
  - {name: station_1, rect: [22.0, 23.8, 24.0, 26.2]}
  - {name: station_2, rect: [36.0, 23.8, 38.0, 26.2]}
  - {name: station_3, rect: [50.0, 23.8, 52.0, 26.2]}
  # work area 1: four workbenches
  - {name: bench_1a, rect: [22.0, 32.0, 25.0, 33.0]}
  - {name: bench_1b, rect: [27.0, 32.0, 30.0, 33.0]}
  - {name: bench_1c, rect: [22.0, 36.5, 25.0, 37.5]}
  - {name: bench_1d, rect: [27.0, 36.5, 30.0, 37.5]}
  # work area 2: two long benches
  - {name: bench_2a, rect: [41.0, 33.0, 51.0, 34.0]}
  - {name: bench_2b, rect: [41.0, 37.0, 51.0, 38.0]}
  # machines in the upper right
  - {name: press, rect: [57.0, 32.0, 62.0, 36.0]}
  - {name: lathe, rect: [66.0, 31.5, 69.0, 34.5]}
  - {name: mill, rect: [72.0, 31.5, 75.0, 34.5]}
  # partition wall between the work areas and the parking, with a door
  - {name: partition_west, rect: [11.0, 33.0, 11.5, 49.6]}
  # break room 1 (upper right corner) and break room 2 (top middle), doors cut below
  - {name: break1_wall_w, rect: [66.0, 40.0, 66.4, 49.6]}
  - {name: break1_wall_s, rect: [66.0, 40.0, 79.6, 40.4]}
  - {name: break2_wall_w, rect: [34.0, 43.0, 34.4, 49.6]}
  - {name: break2_wall_e, rect: [45.6, 43.0, 46.0, 49.6]}
  - {name: break2_wall_s, rect: [34.0, 43.0, 46.0, 43.4]}
  # a column grid in the upper half
  - {name: column_1, rect: [34.5, 30.0, 35.5, 31.0]}
  - {name: column_2, rect: [54.5, 40.0, 55.5, 41.0]}
  - {name: column_3, rect: [18.5, 43.0, 19.5, 44.0]}
openings:
  - {name: partition_door, rect: [10.9, 38.0, 11.6, 41.0]}
  - {name: break1_door, rect: [71.0, 39.9, 73.0, 40.5]}
  - {name: break2_door, rect: [39.0, 42.9, 41.0, 43.5]}
