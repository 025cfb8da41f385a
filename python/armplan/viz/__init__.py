"""Pictures of a plan: static figures (matplotlib) and a self-contained interactive HTML view."""
