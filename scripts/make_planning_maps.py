#!/usr/bin/python3
"""Writes the example planning maps under scenarios/maps/ (ROS map_server YAML + PGM P5).

Each map is drawn from rectangles of obstacle on a free floor with a wall all round, at 0.02 m
per pixel, so that the files are small and the scenes exact:

  bays.pgm      a row of four parking bays off a lane (5.0 x 3.2 m)
  l-corridor    an L of corridors 1.1 m wide, a dock at the top of its upright (6.0 x 4.0 m)
  yard.pgm      a yard with boxes placed by a seeded generator (6.0 x 5.0 m)

Usage: scripts/make_planning_maps.py [OUT_DIR]   (default scenarios/maps)
"""
import os
import random
import sys

RES = 0.02


def blank(width_m, height_m):
    w, h = round(width_m / RES), round(height_m / RES)
    return w, h, [[254] * w for _ in range(h)]


def box(img, x0, y0, x1, y1):
    """Marks [x0, x1] x [y0, y1] (metres, map frame with the origin at the lower left)."""
    w, h, px = img
    for j in range(max(0, int(y0 / RES)), min(h, int(round(y1 / RES)))):
        for i in range(max(0, int(x0 / RES)), min(w, int(round(x1 / RES)))):
            px[h - 1 - j][i] = 0  # row 0 is the top


def walls(img, t=0.06):
    w, h, _ = img
    W, H = w * RES, h * RES
    box(img, 0, 0, W, t)
    box(img, 0, H - t, W, H)
    box(img, 0, 0, t, H)
    box(img, W - t, 0, W, H)


def write(out, name, img, comment):
    w, h, px = img
    with open(os.path.join(out, name + ".pgm"), "wb") as f:
        f.write(b"P5\n# %s\n%d %d\n255\n" % (comment.encode(), w, h))
        for row in px:
            f.write(bytes(row))
    with open(os.path.join(out, name + ".yaml"), "w") as f:
        f.write("# %s (scripts/make_planning_maps.py)\n" % comment)
        f.write("image: %s.pgm\nresolution: %g\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
                "occupied_thresh: 0.65\nfree_thresh: 0.196\nmode: trinary\n" % (name, RES))


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "scenarios/maps"
    os.makedirs(out, exist_ok=True)

    bays = blank(5.0, 3.2)
    walls(bays)
    # Four bays 0.5 m wide and 0.8 m deep along the bottom wall, x from 2.0 m, dividers 0.06 m.
    for k in range(5):
        x = 2.0 + k * 0.56
        box(bays, x, 0, x + 0.06, 0.86)
    write(out, "bays", bays, "a row of four parking bays off a lane")

    ell = blank(6.0, 4.0)
    walls(ell)
    box(ell, 0, 1.2, 3.7, 4.0)      # the horizontal leg is y in [0.06, 1.2], the whole width
    box(ell, 4.8, 1.2, 6.0, 4.0)    # the vertical leg is x in [3.7, 4.8]
    box(ell, 3.7, 3.5, 4.05, 4.0)   # the dock: a bay 0.45 m wide at the top of the leg
    box(ell, 4.5, 3.5, 4.8, 4.0)
    write(out, "l-corridor", ell, "an L corridor to a dock")

    yard = blank(6.0, 5.0)
    walls(yard)
    rng = random.Random(28)
    placed = 0
    while placed < 6:
        w, h = rng.uniform(0.3, 0.7), rng.uniform(0.3, 0.7)
        x, y = rng.uniform(0.5, 5.5 - w), rng.uniform(0.5, 4.5 - h)
        # Keep the start (lower left) and the goal (upper right) areas clear.
        if x < 2.6 and y < 1.6 or x + w > 3.6 and y + h > 3.2:
            continue
        box(yard, x, y, x + w, y + h)
        placed += 1
    write(out, "yard", yard, "a yard with six boxes (seed 28)")


if __name__ == "__main__":
    main()
