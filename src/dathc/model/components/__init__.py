"""One module per piece of equipment: pure functions of SI values and a frozen parameter class."""
