"""The compiler: a behaviour of the model into read-only numpy tables (:mod:`.tables`)."""
