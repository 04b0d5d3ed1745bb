"""The scripted expert driver: a Reeds-Shepp / hybrid A* planner and a path tracker that yields to pedestrians."""
