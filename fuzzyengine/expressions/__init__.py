"""The signal and selector expression language: parsed with lark, checked for names, kinds
and ranks, and compiled to numpy."""
