"""The pipeline: end-effector searches, the whole-arm planner and its baselines, smoothing,
time parameterisation, the result and its independent check."""
