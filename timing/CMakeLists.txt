# Time base: the Clock interface (steady, scaled, manual) and the duration histogram. Std only.
hilstation_library(timing)
