"""The rule language: its statements (:mod:`.statements`), reserved words, the LALR parser with
located errors (:mod:`.parser`), and the formatter that writes statements back as text."""
