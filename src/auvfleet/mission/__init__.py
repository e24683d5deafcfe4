"""The fleet mission: vehicle model, improved DWA, prediction, cooperation, simulation."""
