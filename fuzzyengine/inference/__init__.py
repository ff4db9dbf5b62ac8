"""Inference on compiled tables: memberships and firing, aggregation and defuzzification, the
one-sample path, explanations, and the :class:`~.engine.Engine` front door."""
