"""hitab.training."""
