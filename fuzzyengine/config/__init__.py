"""Config files: YAML with positions (:mod:`.source`), JSON Schemas (:mod:`.schema`), the table
of document kinds (:mod:`.kinds`) and the front door that runs every pass (:mod:`.validation`)."""
