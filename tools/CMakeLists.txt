# Post-processing tools (segdem-merge).
