#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Writes the layout files of Songdo scenes 00972 and 03936 (docs/synthetic.md, "Layout files").

The lanes were traced by eye on the 3840 x 2160 frames of ../shared/data/songdo-scenes (lane
centre lines in scene pixels, 60 px = 3 m at 0.05 m/px, right-hand traffic); this script records
the traced numbers and writes them in the layout-file format, one route per movement with split
signal phasing (one group per approach). Check a result with
`geotrack layout --check FILE --draw SCENE.jpg --png OUT.png`. Standard library only."""
import sys

W = 60  # lane width (px)


def lane(name, p0, p1):
    return f"lane {name} {W} {p0[0]:g},{p0[1]:g} {p1[0]:g},{p1[1]:g}"


def write(path, scene, lanes, routes, header=""):
    with open(path, "w") as f:
        f.write("geotrack-layout 1\n")
        f.write(header)
        f.write(f"scene {scene} 3840 2160\ngsd 0.05\nsignal_groups 4\n")
        f.write("# lane NAME WIDTH_PX X,Y X,Y ...   (scene px, in the direction of travel)\n")
        f.writelines(l + "\n" for l in lanes)
        f.write("# route NAME FROM_LANE TO_LANE|- straight|left|right GROUP FLOW_VEH_PER_H\n")
        f.writelines(r + "\n" for r in routes)


def routes_of(spec, through=400, turn=160):
    out = []
    for name, a, b, move, group in spec:
        out.append(f"route {name} {a} {b} {move} {group} {through if move == 'straight' else turn}")
    return out


def scene_00972(path):
    # A boulevard of two one-way carriageways 40 m apart (a park between them) crossed by a
    # north-south road whose two arms are offset by ~300 px. Westbound on the upper carriageway,
    # eastbound on the lower one; stop lines at the crosswalks.
    L = []
    for i, y in enumerate([1395, 1455, 1515, 1575], 1):  # eastbound approach (lower west), lane 1 = north
        L.append(lane(f"W-in-{i}", (-300, y), (1430, y)))
    for i, y in enumerate([1410, 1470, 1530], 1):  # eastbound exit (lower east)
        L.append(lane(f"E-out-{i}", (2780, y), (4140, y)))
    for i, y in enumerate([690, 620, 550, 480], 1):  # westbound approach (upper east), lane 1 = south
        L.append(lane(f"E-in-{i}", (4140, y), (2640, y)))
    for i, y in enumerate([620, 560, 500, 440], 1):  # westbound exit (upper west)
        L.append(lane(f"W-out-{i}", (1350, y), (-300, y)))
    for i, x in enumerate([1820, 1760, 1700, 1640], 1):  # southbound approach, lane 1 = east
        L.append(lane(f"N-in-{i}", (x, -300), (x, 70)))
    for i, x in enumerate([1920, 1990, 2060], 1):  # northbound exit (north)
        L.append(lane(f"N-out-{i}", (x, 230), (x, -300)))
    for i, x in enumerate([2250, 2320, 2390, 2450], 1):  # northbound approach (south), lane 1 = west
        L.append(lane(f"S-in-{i}", (x, 2460), (x, 1990)))
    for i, x in enumerate([1990, 2060, 2130], 1):  # southbound exit (south)
        L.append(lane(f"S-out-{i}", (x, 1830), (x, 2460)))
    R = routes_of([
        ("EB-left", "W-in-1", "N-out-1", "left", 0), ("EB-straight-2", "W-in-2", "E-out-1", "straight", 0),
        ("EB-straight-3", "W-in-3", "E-out-2", "straight", 0), ("EB-right", "W-in-4", "S-out-3", "right", 0),
        ("WB-left", "E-in-1", "S-out-1", "left", 1), ("WB-straight-2", "E-in-2", "W-out-1", "straight", 1),
        ("WB-straight-3", "E-in-3", "W-out-2", "straight", 1), ("WB-right", "E-in-4", "N-out-3", "right", 1),
        ("SB-left", "N-in-1", "E-out-1", "left", 2), ("SB-straight-2", "N-in-2", "S-out-1", "straight", 2),
        ("SB-straight-3", "N-in-3", "S-out-2", "straight", 2), ("SB-right", "N-in-4", "W-out-4", "right", 2),
        ("NB-left", "S-in-1", "W-out-1", "left", 3), ("NB-straight-2", "S-in-2", "N-out-1", "straight", 3),
        ("NB-straight-3", "S-in-3", "N-out-2", "straight", 3), ("NB-right", "S-in-4", "E-out-3", "right", 3),
    ])
    write(path, "00972", L, R, "# Songdo scene 00972 (Songdo Vision, CC-BY-4.0), traced by eye; written by trace.py\n")


def scene_03936(path):
    # A skewed four-arm intersection: the north and south arms run NNE-SSW (0.35 px of x per px of
    # y in the north, 0.09 in the south); westbound on the upper west/east roads, eastbound on the
    # lower ones.
    L = []
    for i, y in enumerate([1180, 1240, 1300, 1360, 1420], 1):  # eastbound approach (lower west), lane 1 = north
        L.append(lane(f"W-in-{i}", (-300, y), (1300, y)))
    for i, y in enumerate([1340, 1400, 1460], 1):  # eastbound exit (lower east)
        L.append(lane(f"E-out-{i}", (2760, y), (4140, y)))
    for i, y in enumerate([835, 775, 715, 655], 1):  # westbound approach (upper east), lane 1 = south
        L.append(lane(f"E-in-{i}", (4140, y), (2480, y)))
    for i, y in enumerate([865, 805, 745], 1):  # westbound exit (upper west)
        L.append(lane(f"W-out-{i}", (950, y), (-300, y)))
    for i, x in enumerate([1580, 1520, 1460, 1400, 1340], 1):  # southbound approach, lane 1 = east
        L.append(lane(f"N-in-{i}", (x - 273, -300), (x, 480)))
    for i, x in enumerate([1700, 1760, 1820], 1):  # northbound exit (north)
        L.append(lane(f"N-out-{i}", (x, 420), (x - 252, -300)))
    for i, x in enumerate([2290, 2350, 2410, 2470], 1):  # northbound approach (south), lane 1 = west
        L.append(lane(f"S-in-{i}", (x + 60, 2460), (x, 1790)))
    for i, x in enumerate([2110, 2050, 1990], 1):  # southbound exit (south), lane 1 = east
        L.append(lane(f"S-out-{i}", (x, 1850), (x + 55, 2460)))
    R = routes_of([
        ("EB-left", "W-in-1", "N-out-1", "left", 0), ("EB-straight-2", "W-in-2", "E-out-1", "straight", 0),
        ("EB-straight-3", "W-in-3", "E-out-2", "straight", 0), ("EB-right", "W-in-5", "S-out-3", "right", 0),
        ("WB-left", "E-in-1", "S-out-1", "left", 1), ("WB-straight-2", "E-in-2", "W-out-1", "straight", 1),
        ("WB-straight-3", "E-in-3", "W-out-2", "straight", 1), ("WB-right", "E-in-4", "N-out-3", "right", 1),
        ("SB-left", "N-in-1", "E-out-1", "left", 2), ("SB-straight-2", "N-in-2", "S-out-1", "straight", 2),
        ("SB-straight-3", "N-in-3", "S-out-2", "straight", 2), ("SB-right", "N-in-5", "W-out-3", "right", 2),
        ("NB-left", "S-in-1", "W-out-1", "left", 3), ("NB-straight-2", "S-in-2", "N-out-1", "straight", 3),
        ("NB-straight-3", "S-in-3", "N-out-2", "straight", 3), ("NB-right", "S-in-4", "E-out-3", "right", 3),
    ])
    write(path, "03936", L, R, "# Songdo scene 03936 (Songdo Vision, CC-BY-4.0), traced by eye; written by trace.py\n")


if __name__ == "__main__":
    out = sys.argv[1] if len(sys.argv) > 1 else "."
    scene_00972(f"{out}/00972.layout")
    scene_03936(f"{out}/03936.layout")
