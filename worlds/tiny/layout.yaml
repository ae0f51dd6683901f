# Floor plan of the tiny test world (12 m x 8 m): one block in the middle, so that every task has a
# route above and a route below it. Regenerate with:
#   aplnav world rasterize worlds/tiny/layout.yaml -o worlds/tiny/map.pgm
size: [12.0, 8.0]
resolution: 0.1
wall_thickness: 0.2
obstacles:
  - {name: block, rect: [5.0, 2.5, 7.0, 5.5]}
  - {name: machine, rect: [9.5, 6.5, 10.5, 7.8]}
