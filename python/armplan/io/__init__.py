"""Files in and out: scene files (armplan YAML/JSON, MoveIt planning scenes) and trajectories
(JSON, CSV)."""
