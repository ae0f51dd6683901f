image: map.png
resolution: 0.05
origin: [-10.5, 3.25, 1.5708]
negate: 1
occupied_thresh: 0.9
free_thresh: 0.1
mode: scale
