# test1.bst: geometry statistics of particles (the manual's example 1, section 14.5.1).
# A granular medium of plastic regular pentagons with characteristic sizes 5, 10 and 20 cm,
# in the ratio 6:2:1 by count.
#
# The file is TOML. Units are SI: sizes in metres, densities in kg/m^3; angles in degrees only
# where the key ends in _deg. The characteristic size of a particle is the bounding box of the
# particle before its random rotation: width = horizontal size, height = vertical size.

# format version of .bst files; this program reads version 1
version = 1

# true: every particle is convex (the convex hull of its drawn vertices)
convex = true

# 0 = regular shapes; larger values = more irregular vertex angles and radii
# (the strength of the jitter is irregularity / (1 + irregularity))
irregularity = 0.0

# true: each particle is rotated by a uniform random angle
random_orientation = true

# corners with an interior angle below this (degrees) are cut off; 0 = never cut
min_corner_angle_deg = 60.0

# a cut corner is replaced by two vertices at this fraction of the shorter adjacent edge
# from the old corner, one along each edge
corner_cut = 0.05

# sensitivity depth of the contact method, as a fraction of the particle's inscribed radius
sa_depth_ratio = 0.2

# one [[fractions]] table per kind of particle (the manual's "types of polygon")
[[fractions]]
# vertex count: pentagons
vertices = 5
# relative count of this fraction (any positive number when there is one fraction)
ratio = 1.0
# density of the particles (kg/m^3): a plastic
density = 1800.0
# false: polygons; true would make true disks of diameter = the cell's size
circle = false
# the histogram of characteristic sizes (m): one column per horizontal size,
horizontal_sizes = [0.05, 0.10, 0.20]
# and one row per vertical size
vertical_sizes = [0.05, 0.10, 0.20]
# relative rates of the size cells: rows = vertical sizes, columns = horizontal sizes.
# Only the diagonal is filled: 5x5, 10x10 and 20x20 cm particles in the ratio 6:2:1.
rates = [
    # 0.05  0.10  0.20   (horizontal size, m)
    [6.0, 0.0, 0.0], # vertical size 0.05 m
    [0.0, 2.0, 0.0], # vertical size 0.10 m
    [0.0, 0.0, 1.0], # vertical size 0.20 m
]
