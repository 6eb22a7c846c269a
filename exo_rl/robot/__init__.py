"""The leg as a robot: D-H kinematics, Lagrange dynamics, the two-link swing legs.

Pure numpy (the paper's Sections 2-3).
"""
