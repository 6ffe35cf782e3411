"""Video to motion: frames, keyframes, Bezier/Hermite splines, costs, the optimiser."""
