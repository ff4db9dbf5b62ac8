"""The frozen model of a ruleset (:mod:`.declarations`) and its builder from a schema-valid
document (:mod:`.build`: names resolved, grids expanded, every problem collected)."""
