# a yard with six boxes (seed 28) (scripts/make_planning_maps.py)
image: yard.pgm
resolution: 0.02
origin: [0.0, 0.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
mode: trinary
