"""Data layer: raw HDF5 episodes (``episodes``), atomic writes (``atomic``), LeRobot conversion (``lerobot``),
training-time chunk datasets (``dataset``) and normalization (``vla.policies.normalize``).

Submodules are imported on use; importing ``vla.data`` itself loads nothing heavy.
"""
