"""Colours shared by every auvfleet figure (the PNGs and the browser viewer)."""

#: The colour of the i-th AUV of a fleet (cycled): chosen to read on both the light
#: (shallow) and the dark (deep) end of cmocean's ``deep``.
AUV_COLOURS = ("#ff7f00", "#ffff33", "#4dd2ff", "#ffffff", "#b15928", "#cab2d6")
#: Cylinders, cuboids and moving obstacles.
CYLINDER_FACE = "#d7301f"
CUBOID_FACE = "#f0a35e"
DYNAMIC = "#e7298a"
