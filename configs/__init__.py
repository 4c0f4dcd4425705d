"""Parameter sets (params/*.yaml) and training hyperparameters (*.yml)."""
