"""Plants other than the robot simulator, for the learning loop (the cart-pole)."""
