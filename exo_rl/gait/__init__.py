"""Gait reference: Fourier series, the paper's and the refit gait, fitting and trial readers."""

from exo_rl.gait.series import FourierSeries

__all__ = ["FourierSeries"]
