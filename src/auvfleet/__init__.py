"""auvfleet: cooperative path planning and simulation for fleets of AUVs.

Plans safe, short, energy-aware paths for several autonomous underwater vehicles in 3-D
seabed terrain among static and moving obstacles in layered ocean currents, after
Sun & Lv (2025), Biomimetics 10:536.
"""

__version__ = "0.1.0"
