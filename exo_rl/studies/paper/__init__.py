"""The paper analysis: Ning et al. 2025's numbers beside exo_rl's.

``python -m exo_rl.studies.paper`` writes the report (:mod:`exo_rl.studies.paper.report`).
"""
