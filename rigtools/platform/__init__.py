"""The platform of the paper: its parameters, axis model, vibration and position control."""
