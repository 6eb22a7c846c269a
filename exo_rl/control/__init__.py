"""Controllers of the exoskeleton: the predictor protocol and the analytic baselines."""
