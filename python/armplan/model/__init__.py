"""What is planned for: the scene (convex obstacles), the robot (chain, limits, collision
model) and the transforms between their frames."""
