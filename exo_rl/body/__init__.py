"""The wearer's body: anthropometric tables and scaling, the exoskeleton's links, impairment.

Pure numpy, below the robot and the simulator.
"""
