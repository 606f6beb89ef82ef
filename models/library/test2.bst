# test2.bst: geometry statistics of particles (the manual's example 2, section 14.5.1).
# Big squares of 2 mm side and small round particles of 0.57 mm diameter, six times as many
# round particles as squares: a mixture used to study spontaneous stratification (passive
# sorting of particles by size and shape).
#
# The file is TOML. Units are SI: sizes in metres, densities in kg/m^3; angles in degrees only
# where the key ends in _deg. The characteristic size of a particle is the bounding box of the
# particle before its random rotation: width = horizontal size, height = vertical size.

# format version of .bst files; this program reads version 1
version = 1

# true: every particle is convex (the convex hull of its drawn vertices)
convex = true

# 0 = regular shapes (true squares); a positive value would give irregular quadrangles
# of the same 2 x 2 mm bounding box
irregularity = 0.0

# true: each particle is rotated by a uniform random angle
random_orientation = true

# corners with an interior angle below this (degrees) are cut off; squares have 90-degree
# corners, so nothing is cut here
min_corner_angle_deg = 60.0

# a cut corner is replaced by two vertices at this fraction of the shorter adjacent edge
corner_cut = 0.05

# sensitivity depth of the contact method, as a fraction of the particle's inscribed radius
sa_depth_ratio = 0.2

# fraction 0: squares of 2 mm
[[fractions]]
# vertex count: quadrangles
vertices = 4
# relative count: one square for every six round particles
ratio = 1.0
# density of the particles (kg/m^3)
density = 2400.0
# polygons, not disks
circle = false
# one horizontal and one vertical size (m): a single 2 x 2 mm cell
horizontal_sizes = [0.002]
vertical_sizes = [0.002]
# rates: rows = vertical sizes, columns = horizontal sizes
rates = [[1.0]]

# fraction 1: round particles of 0.57 mm
[[fractions]]
# the manual's "heptagons (interpolated circles)"; with circle = true they are true disks
# and the vertex count only names the fraction
vertices = 7
# relative count: six round particles for every square
ratio = 6.0
# density of the particles (kg/m^3)
density = 2400.0
# true disks of diameter = the cell's size (horizontal and vertical sizes must be equal)
circle = true
# diameter 0.57 mm (m)
horizontal_sizes = [0.00057]
vertical_sizes = [0.00057]
# rates: rows = vertical sizes, columns = horizontal sizes
rates = [[1.0]]
