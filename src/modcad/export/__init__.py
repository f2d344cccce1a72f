"""Writers of robot descriptions (URDF; MJCF with the simulation)."""
