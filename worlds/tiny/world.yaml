# The tiny test world: three endpoint areas (six tasks) around a central block, a short impassable
# assembly line and one pedestrian corridor.
name: tiny
map: map.yaml
areas:
  - id: west
    name: West storage
    kind: storage
    polygon: [[0.2, 0.2], [2.5, 0.2], [2.5, 7.8], [0.2, 7.8]]
    poi: [1.2, 4.0]
    endpoint: true
  - id: east
    name: East dock
    kind: loading_dock
    polygon: [[9.5, 0.2], [11.8, 0.2], [11.8, 6.0], [9.5, 6.0]]
    poi: [10.8, 3.0]
    endpoint: true
  - id: north
    name: North work area
    kind: human_work_area
    polygon: [[4.0, 6.0], [8.0, 6.0], [8.0, 7.8], [4.0, 7.8]]
    poi: [6.0, 6.9]
    endpoint: true
  - id: line
    name: Assembly line
    kind: assembly_line
    polygon: [[8.0, 0.2], [8.6, 0.2], [8.6, 1.4], [8.0, 1.4]]
    poi: [8.3, 0.8]
    impassable: true
  - id: walkway
    name: Walkway
    kind: high_pedestrian_traffic
    polygon: [[3.0, 0.2], [9.0, 0.2], [9.0, 2.4], [3.0, 2.4]]
    poi: [4.0, 1.2]
