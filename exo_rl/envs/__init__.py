"""Gymnasium assist environments (the environment issue, #3); nothing is registered yet."""
