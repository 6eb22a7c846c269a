"""The MuJoCo model: its plan from the config, the MjSpec builder, the name-to-id index."""
