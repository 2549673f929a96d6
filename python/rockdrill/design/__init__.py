"""The classical linear (constant-pressure) theory of hydraulic impactors."""
