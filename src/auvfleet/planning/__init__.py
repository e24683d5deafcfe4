"""Global path planning: problems, benchmark functions and population-based optimizers."""
